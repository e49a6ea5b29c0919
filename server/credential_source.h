#pragma once
// Where the server's credentials are kept: the SQLite store
// (storage/map_store.h, via store_credential_source.h) in production, a fake
// in unit tests. Rows carry salted hashes, never secrets
// (auth/credential_hash.h).
//
// Thread safety: implementations must be safe to call from any thread (the
// authenticator runs on the worker pool, several Hellos at once).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/expected.h"
#include "storage/map_store.h"

namespace vlp::server {

class CredentialSource {
 public:
  virtual ~CredentialSource() = default;
  // As storage::MapStore's add_credential / find_credential / ... .
  virtual Expected<storage::CredentialRow> add(const storage::CredentialRow& row) = 0;
  virtual Expected<std::optional<storage::CredentialRow>> find(std::string_view key_id) = 0;
  virtual Expected<std::vector<storage::CredentialRow>> list() = 0;
  virtual Expected<storage::CredentialRow> revoke(std::string_view name) = 0;
  // Only grows; read often (server/revocation_watch.h), so one cheap read.
  virtual Expected<std::uint64_t> revoked_count() = 0;
  virtual Expected<std::vector<std::string>> revoked_keys() = 0;
};

}  // namespace vlp::server
