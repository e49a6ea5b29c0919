#include "server/session_registry.h"

namespace vlp::server {

std::uint64_t SessionRegistry::add(std::weak_ptr<SessionHandle> session) {
  std::lock_guard lock(mutex_);
  const std::uint64_t id = next_id_++;
  sessions_.emplace(id, Entry{std::move(session), {}});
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
    for (const auto& [id, entry] : sessions_) {
      if (auto s = entry.session.lock()) live.push_back(std::move(s));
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
    for (const auto& [id, entry] : sessions_) {
      if (auto s = entry.session.lock()) live.push_back(std::move(s));
    }
  }
  for (const auto& s : live) s->shut_down();
}

bool SessionRegistry::attach_credential(std::uint64_t id, const std::string& key_id) {
  std::lock_guard lock(mutex_);
  if (revoked_keys_.contains(key_id)) return false;
  const auto it = sessions_.find(id);
  if (it != sessions_.end()) it->second.credential_key_id = key_id;
  return true;
}

std::size_t SessionRegistry::end_sessions_of(const std::string& key_id, const std::string& message) {
  std::vector<std::shared_ptr<SessionHandle>> doomed;
  {
    std::lock_guard lock(mutex_);
    revoked_keys_.insert(key_id);
    for (auto& [id, entry] : sessions_) {
      if (entry.credential_key_id != key_id) continue;
      entry.credential_key_id.clear();  // told once
      if (auto s = entry.session.lock()) doomed.push_back(std::move(s));
    }
  }
  // Outside the lock: a session's close removes itself from the registry.
  for (const auto& s : doomed) s->end_for_revoked_credential(message);
  return doomed.size();
}

}  // namespace vlp::server
