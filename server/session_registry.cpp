#include "server/session_registry.h"

namespace vlp::server {

std::uint64_t SessionRegistry::add(std::weak_ptr<SessionHandle> session) {
  std::lock_guard lock(mutex_);
  const std::uint64_t id = next_id_++;
  sessions_.emplace(id, std::move(session));
  return id;
}

void SessionRegistry::remove(std::uint64_t id) {
  std::lock_guard lock(mutex_);
  sessions_.erase(id);
}

std::size_t SessionRegistry::size() const {
  std::lock_guard lock(mutex_);
  return sessions_.size();
}

std::vector<v1::SessionInfo> SessionRegistry::describe_all() const {
  std::vector<std::shared_ptr<SessionHandle>> live;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, weak] : sessions_) {
      if (auto s = weak.lock()) live.push_back(std::move(s));
    }
  }
  std::vector<v1::SessionInfo> out;
  for (const auto& s : live) {
    v1::SessionInfo info;
    if (s->describe(info)) out.push_back(std::move(info));
  }
  return out;
}

void SessionRegistry::shut_down_all() {
  std::vector<std::shared_ptr<SessionHandle>> live;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, weak] : sessions_) {
      if (auto s = weak.lock()) live.push_back(std::move(s));
    }
  }
  for (const auto& s : live) s->shut_down();
}

}  // namespace vlp::server
