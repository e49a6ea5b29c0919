#pragma once
// The live sessions, for the admin Sessions listing and for shutdown.
// Sessions register after accept and unregister when they end; the registry
// holds weak references so it never keeps a closed session alive.
//
// Thread safety: all members are safe to call concurrently.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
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
};

class SessionRegistry {
 public:
  std::uint64_t add(std::weak_ptr<SessionHandle> session);
  void remove(std::uint64_t id);
  std::size_t size() const;
  std::vector<v1::SessionInfo> describe_all() const;
  void shut_down_all();

 private:
  mutable std::mutex mutex_;
  std::uint64_t next_id_ = 1;
  std::map<std::uint64_t, std::weak_ptr<SessionHandle>> sessions_;
};

}  // namespace vlp::server
