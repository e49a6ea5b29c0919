#pragma once
// The SQLite store's credentials table (storage/credential_rows.cpp) as the
// server's CredentialSource; it shares the MapStore with StoreMapSource.
//
// Thread safety: MapStore serialises itself.

#include <memory>

#include "server/credential_source.h"
#include "storage/map_store.h"

namespace vlp::server {

class StoreCredentialSource final : public CredentialSource {
 public:
  explicit StoreCredentialSource(std::shared_ptr<storage::MapStore> store) : store_(std::move(store)) {}

  Expected<storage::CredentialRow> add(const storage::CredentialRow& row) override { return store_->add_credential(row); }
  Expected<std::optional<storage::CredentialRow>> find(std::string_view key_id) override {
    return store_->find_credential(key_id);
  }
  Expected<std::vector<storage::CredentialRow>> list() override { return store_->list_credentials(); }
  Expected<storage::CredentialRow> revoke(std::string_view name) override { return store_->revoke_credential(name); }
  Expected<std::uint64_t> revoked_count() override { return store_->revoked_credential_count(); }
  Expected<std::vector<std::string>> revoked_keys() override { return store_->revoked_credential_keys(); }

 private:
  std::shared_ptr<storage::MapStore> store_;
};

}  // namespace vlp::server
