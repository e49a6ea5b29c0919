#include "server/revocation_watch.h"

#include <map>
#include <string>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <spdlog/spdlog.h>

#include "server/credential_admin.h"
#include "server/run_on_pool.h"

namespace vlp::server {

namespace asio = boost::asio;

void RevocationWatch::start() {
  if (!context_.credentials) return;
  asio::co_spawn(timer_.get_executor(), loop(), [](std::exception_ptr e) {
    if (!e) return;
    try {
      std::rethrow_exception(e);
    } catch (const std::exception& ex) {
      spdlog::error("revocation watch failed: {}", ex.what());
    }
  });
}

void RevocationWatch::stop() {
  stopped_ = true;
  timer_.cancel();
}

bool RevocationWatch::check() {
  Expected<std::uint64_t> count = context_.credentials->revoked_count();
  if (!count) {
    spdlog::warn("revoked credentials cannot be read: {}", count.error().message);
    return false;
  }
  // The first read only sets the mark: sessions admitted since the start
  // were checked against the store at their Hello.
  const bool moved = last_count_ && *last_count_ != *count;
  last_count_ = *count;
  if (!moved) return true;
  Expected<std::vector<std::string>> keys = context_.credentials->revoked_keys();
  if (!keys) {
    spdlog::warn("revoked credentials cannot be read: {}", keys.error().message);
    last_count_.reset();  // try again next time
    return false;
  }
  // Names for the sessions' message; the key id if the list fails.
  std::map<std::string, std::string> names;
  if (Expected<std::vector<storage::CredentialRow>> rows = context_.credentials->list()) {
    for (const storage::CredentialRow& row : *rows) names.emplace(row.key_id, row.name);
  }
  for (const std::string& key : *keys) {
    const auto named = names.find(key);
    const std::string name = named == names.end() ? key : named->second;
    if (const std::size_t ended = context_.sessions.end_sessions_of(key, revoked_session_message(name)); ended > 0) {
      spdlog::info("credential '{}' was revoked in the store; {} live session(s) end", name, ended);
    }
  }
  return true;
}

asio::awaitable<void> RevocationWatch::loop() {
  const auto poll = [this] { return check(); };
  while (!stopped_) {
    co_await run_on(context_.workers, poll);
    if (stopped_) co_return;
    timer_.expires_after(kRevocationPollInterval);
    auto [ec] = co_await timer_.async_wait(asio::as_tuple(asio::use_awaitable));
    if (ec) co_return;
  }
}

}  // namespace vlp::server
