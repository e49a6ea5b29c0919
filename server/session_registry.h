#pragma once
// The live sessions, for the admin Sessions listing, for shutdown, and for
// ending the sessions of a revoked credential. Sessions register after
// accept and unregister when they end; the registry holds weak references
// so it never keeps a closed session alive.
//
// Thread safety: all members are safe to call concurrently.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "vlp/v1/admin.pb.h"

namespace vlp::server {

class SessionHandle {
 public:
  virtual ~SessionHandle() = default;
  // Thread-safe: a snapshot; robot sessions only (admin ones return false).
  virtual bool describe(v1::SessionInfo& out) const = 0;
  // Thread-safe: starts the graceful close (answer in-flight frames, send
  // SHUTTING_DOWN, close).
  virtual void shut_down() = 0;
  // Thread-safe: the credential the session was admitted with has been
  // revoked: a fatal Error AUTHENTICATION_FAILED with `message`, then the
  // connection closes (frames in flight are not answered).
  virtual void end_for_revoked_credential(std::string message) = 0;
};

class SessionRegistry {
 public:
  std::uint64_t add(std::weak_ptr<SessionHandle> session);
  void remove(std::uint64_t id);
  std::size_t size() const;
  std::vector<v1::SessionInfo> describe_all() const;
  void shut_down_all();

  // Session `id` was admitted with the credential `key_id`. False if that
  // credential was revoked (end_sessions_of) meanwhile: the session must
  // refuse, since the revocation may have looked for it before it was here.
  bool attach_credential(std::uint64_t id, const std::string& key_id);
  // Ends every session admitted with `key_id` (end_for_revoked_credential)
  // and remembers the key as revoked; returns how many were told.
  std::size_t end_sessions_of(const std::string& key_id, const std::string& message);

 private:
  struct Entry {
    std::weak_ptr<SessionHandle> session;
    std::string credential_key_id;  // empty: none attached
  };

  mutable std::mutex mutex_;
  std::uint64_t next_id_ = 1;
  std::map<std::uint64_t, Entry> sessions_;
  // Revoked key ids seen by this process: at most the store's rows
  // (storage::kMaxCredentials), 16 bytes each.
  std::set<std::string> revoked_keys_;
};

}  // namespace vlp::server
