#include "server/server.h"

#include <atomic>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>
#include <spdlog/spdlog.h>

#include "server/accept_backoff.h"
#include "server/descriptor_budget.h"
#include "server/io_loop.h"
#include "server/feed_session.h"
#include "server/http_server.h"
#include "server/robot_pipeline.h"
#include "server/run_on_pool.h"
#include "server/session.h"
#include "server/web_files.h"
#include "server/wire_replies.h"
#include "transport/make_transport.h"

namespace vlp::server {
namespace {

namespace asio = boost::asio;
using asio::awaitable;
using asio::ip::tcp;
constexpr auto kTuple = asio::as_tuple(asio::use_awaitable);
// After the sessions' own grace, how long the server waits for them to close.
constexpr std::chrono::milliseconds kCloseMargin{2000};

std::size_t worker_count(const ServerConfig& config) {
  if (config.worker_threads > 0) return config.worker_threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 2 : hw;
}

auto log_failure(const char* what) {
  return [what](std::exception_ptr e) {
    if (!e) return;
    try {
      std::rethrow_exception(e);
    } catch (const std::exception& ex) {
      spdlog::error("{} failed: {}", what, ex.what());
    }
  };
}

template <typename Socket>
std::string peer_address(const Socket& socket) {
  boost::system::error_code ec;
  const auto endpoint = socket.remote_endpoint(ec);
  return ec ? std::string("?") : endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
}

Status bind(tcp::acceptor& acceptor, const std::string& address, std::uint16_t port, const char* what) {
  boost::system::error_code ec;
  const auto ip = asio::ip::make_address(address, ec);
  if (ec) return make_error(ErrorCode::kInvalidArgument, std::string(what) + " address '" + address + "': " + ec.message());
  const tcp::endpoint endpoint(ip, port);
  acceptor.open(endpoint.protocol(), ec);
  if (!ec) acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) acceptor.bind(endpoint, ec);
  if (!ec) acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    return make_error(ErrorCode::kIoError,
                      std::string("cannot listen for ") + what + " on " + address + ":" + std::to_string(port) + ": " +
                          ec.message());
  }
  return Status::Ok();
}

}  // namespace

Server::Server(ServerConfig config, std::shared_ptr<MapSource> maps, std::shared_ptr<CredentialSource> credentials) {
  const std::size_t workers = worker_count(config);
  context_ = std::make_unique<ServerContext>(std::move(config), std::move(maps), std::move(credentials), workers);
  revocations_.emplace(io_, *context_);
}

Server::~Server() {
  request_stop();
  wait();
}

Status Server::start() {
  const ServerConfig& config = context_->config;
  if (Status s = start_transport(); !s.ok()) return s;
  for (const std::string& warning : token_warnings(config)) spdlog::warn("{}", warning);
  if (!context_->credentials) spdlog::warn("no credential store: only the configured tokens are accepted");
  Expected<std::uint64_t> descriptors = descriptor_soft_limit();
  if (!descriptors) return descriptors.error();
  if (Status s = check_descriptor_budget(config.max_connections, *descriptors); !s.ok()) return s;
  // Surveys in progress before the restart are back before any robot is.
  const std::int64_t idle_ns = std::int64_t{config.survey_idle_timeout_s} * 1'000'000'000;
  Expected<SurveyRestoreStats> restored = context_->survey_checkpoints.restore(server_time_ns(), idle_ns);
  if (!restored) {
    spdlog::warn("survey checkpoints cannot be read; surveys start afresh: {}", restored.error().message);
  } else {
    for (const std::string& why : restored->refused) spdlog::warn("survey checkpoint not resumed: {}", why);
    if (restored->restored + restored->expired > 0) {
      spdlog::info("{} survey(s) resumed from their checkpoints, {} closed as idle", restored->restored,
                   restored->expired);
    }
  }
  // The maps are known before the first robot is (and /readyz says so).
  if (Expected<RefreshResult> checked = context_->maps.refresh(); !checked) {
    spdlog::warn("the map store cannot be read (/readyz answers 503 until it can): {}", checked.error().message);
  }
  if (config.mqtt.enabled) {
    Expected<std::unique_ptr<MqttPublisher>> mqtt = MqttPublisher::start(config.mqtt, context_->metrics.mqtt);
    if (!mqtt) return mqtt.error();
    context_->mqtt = std::move(*mqtt);
    spdlog::info("MQTT: publishing positions to the broker at {}:{}{} (connecting in the background)",
                 config.mqtt.host, config.mqtt.port, config.mqtt.ca_file.empty() ? "" : " over TLS");
  }
  if (Status s = bind(acceptor_, config.listen_address, config.port, "robots"); !s.ok()) return s;
  port_ = acceptor_.local_endpoint().port();
  if (config.http_enabled) {
    if (Status s = start_http(); !s.ok()) return s;
  }
  asio::co_spawn(io_, accept_loop(), log_failure("accept loop"));
  asio::co_spawn(io_, map_poll_loop(), log_failure("map poll"));
  asio::co_spawn(io_, learning_flush_loop(), log_failure("learning flush"));
  revocations_->start();
  asio::co_spawn(io_, survey_flush_loop(), log_failure("survey flush"));
  if (supervisor_.heartbeat && supervisor_.heartbeat_interval.count() > 0) {
    asio::co_spawn(io_, heartbeat_loop(), log_failure("supervisor heartbeat"));
  }
  io_thread_ = std::thread([this] {
    run_io_loop(io_, std::chrono::microseconds(context_->config.io_batch_window_us));
  });
  if (http_service_) http_thread_ = std::thread([this] { http_io_.run(); });
  return Status::Ok();
}

Status Server::start_transport() {
  const ServerConfig& config = context_->config;
  if (config.transport == transport::Kind::kPlain) {
    spdlog::warn("{}", transport_warning(config));
    return Status::Ok();
  }
  if (config.tls.certificate_file.empty() || config.tls.private_key_file.empty()) {
    return validate(config);  // says what to set, or how to choose plain TCP
  }
  Expected<std::shared_ptr<transport::TlsContext>> made = transport::make_server_context(config.tls);
  if (!made) return made.error();
  tls_context_ = std::move(*made);
  const char* clients = config.tls.client_ca_file.empty()      ? "not asked for"
                        : config.tls.require_client_certificate ? "required"
                                                                : "asked for, optional";
  spdlog::info("robots and admin tools connect over TLS 1.3 (certificate {}; client certificates {})",
               config.tls.certificate_file, clients);
  return Status::Ok();
}

Status Server::start_http() {
  const ServerConfig& config = context_->config;
  if (Status s = bind(http_acceptor_, config.http_address, config.http_port, "http"); !s.ok()) return s;
  http_port_ = http_acceptor_.local_endpoint().port();
  std::filesystem::path web_root = config.web_root;
  if (!web_root.empty()) {
    if (Status s = check_web_root(web_root); !s.ok()) return s;
  } else {
    web_root = default_web_root();
  }
  if (web_root.empty()) {
    spdlog::info("http: the web map is off: no page beside the executable, and no web_root configured");
  } else {
    spdlog::info("http: the web map at /map/ from {}", web_root.string());
  }
  http_service_ =
      std::make_unique<HttpService>(*context_, [this] { return stop_requested_.load(); }, std::move(web_root));
  HttpServerLimits limits;
  limits.request_timeout = std::chrono::milliseconds(config.http_request_timeout_ms);
  asio::co_spawn(http_io_,
                 serve_http(http_acceptor_,
                            [service = http_service_.get()](const HttpRequest& request, HttpPeer& peer) {
                              return service->handle(request, peer);
                            },
                            limits,
                            [metrics = &context_->metrics](unsigned status) { metrics->count_http_response(status); }),
                 log_failure("http endpoint"));
  // Sends the feed's pending positions and wakes its subscribers' writers.
  asio::co_spawn(http_io_, run_feed_ticker(context_->feed, context_->maps), log_failure("feed ticker"));
  return Status::Ok();
}

void Server::stop_http() {
  asio::post(http_io_, [this] {
    boost::system::error_code ignored;
    http_acceptor_.close(ignored);
    // Open connections end with the context (a request in flight is cut).
    http_io_.stop();
  });
}

void Server::stop_on_signals() {
  signals_.emplace(io_, SIGINT, SIGTERM);
  signals_->async_wait([this](const boost::system::error_code& ec, int signal) {
    if (ec) return;
    spdlog::info("signal {}: shutting down", signal);
    request_stop();
  });
}

void Server::request_stop() {
  if (stop_requested_.exchange(true)) return;
  if (supervisor_.stopping) supervisor_.stopping(context_->sessions.size());
  asio::co_spawn(io_, shutdown_sequence(), log_failure("shutdown"));
}

void Server::wait() {
  if (joined_) return;
  if (io_thread_.joinable()) io_thread_.join();
  if (http_thread_.joinable()) http_thread_.join();
  // Pipelines finish their strand work (and expiry timers) before the pool ends.
  context_->workers.join();
  context_->admin_workers.join();
  context_->mqtt.reset();  // no position comes any more
  joined_ = true;
}

awaitable<void> Server::accept_loop() {
  const std::uint32_t max_connections = context_->config.max_connections;
  AcceptBackoff backoff("robot listener");
  for (;;) {
    auto strand = asio::make_strand(io_);
    std::optional<tcp::socket> accepted = co_await accept_with_backoff(acceptor_, strand, backoff);
    if (!accepted) co_return;
    tcp::socket socket = std::move(*accepted);
    if (context_->metrics.connections_open.load(std::memory_order_relaxed) >= max_connections) {
      context_->metrics.connections_rejected.fetch_add(1, std::memory_order_relaxed);
      // Once per spell at the cap, not once per connection (a flood of
      // them would flood the log); vlp_connections_rejected_total counts.
      if (!rejecting_) {
        spdlog::warn("connections refused from {}: {} connections open (max_connections); logged once until one is "
                     "admitted again", peer_address(socket), max_connections);
      }
      rejecting_ = true;
      asio::co_spawn(strand, reject(std::move(socket)), log_failure("reject"));
      continue;
    }
    rejecting_ = false;
    std::make_shared<Session>(transport::make_server_transport(std::move(socket), tls_context_), strand, *context_)
        ->start();
  }
}

awaitable<void> Server::reject(tcp::socket socket) {
  context_->metrics.count_error(v1::RESULT_CODE_TOO_MANY_CONNECTIONS);
  boost::system::error_code ignored;
  if (tls_context_) {
    // A TLS client cannot read a plain Error, and a handshake to say it in
    // TLS would spend the CPU the cap protects: closed unanswered.
    socket.close(ignored);
    co_return;
  }
  const std::vector<std::uint8_t> error =
      encode_error(v1::RESULT_CODE_TOO_MANY_CONNECTIONS,
                   "the server is at its limit of " + std::to_string(context_->config.max_connections) + " connections",
                   0, true);
  co_await asio::async_write(socket, asio::buffer(error), kTuple);
  socket.shutdown(tcp::socket::shutdown_both, ignored);
  socket.close(ignored);
}

awaitable<void> Server::map_poll_loop() {
  const auto period = std::chrono::milliseconds(context_->config.map_poll_interval_ms);
  while (!stop_requested_) {
    poll_timer_.expires_after(period);
    auto [ec] = co_await poll_timer_.async_wait(kTuple);
    if (ec || stop_requested_) co_return;
    // The store is disk I/O: checked on the pool.
    const auto refresh = [this] { return context_->maps.refresh(); };
    Expected<RefreshResult> result = co_await run_on(context_->workers, refresh);
    if (!result) {
      spdlog::warn("map check failed: {}", result.error().message);
    } else if (result->updated + result->removed > 0) {
      context_->metrics.map_updates.fetch_add(result->updated + result->removed, std::memory_order_relaxed);
      spdlog::info("map check: {} building(s) updated, {} removed by another process", result->updated,
                   result->removed);
    }
  }
}

void Server::flush_learnings() {
  const std::vector<LearningRecord> records = context_->learnings.take();
  if (Status s = context_->maps.source_save_learnings(records); !s) {
    spdlog::warn("{} robots' learning was not stored: {}", records.size(), s.error().message);
  }
}

awaitable<void> Server::learning_flush_loop() {
  while (!stop_requested_) {
    learning_timer_.expires_after(kLearningFlushInterval);
    auto [ec] = co_await learning_timer_.async_wait(kTuple);
    if (ec || stop_requested_) co_return;
    // Positioning kept for robots that did not come back: finished, so
    // that their last learning reaches the store in the next flush.
    for (const auto& pipeline : context_->continuity.expire(std::chrono::steady_clock::now(), kResumeWindow)) {
      pipeline->finish([] {});
    }
    co_await run_on(context_->workers, [this] {
      flush_learnings();
      return true;
    });
  }
}

void Server::flush_surveys() {
  const std::int64_t idle_ns = std::int64_t{context_->config.survey_idle_timeout_s} * 1'000'000'000;
  for (const auto& survey : context_->surveys.expire_idle(server_time_ns(), idle_ns)) {
    const SurveyProgress p = survey->progress();
    context_->metrics.surveys_expired.fetch_add(1, std::memory_order_relaxed);
    spdlog::info("survey of '{}' (robot '{}', {} frames, {} SLAM poses) had no input for {} s: closed, its "
                 "checkpoint dropped",
                 survey->building(), survey->robot_id(), p.status.frames, p.status.poses,
                 context_->config.survey_idle_timeout_s);
  }
  Expected<SurveyFlushStats> flushed = context_->survey_checkpoints.flush();
  if (!flushed) spdlog::warn("survey checkpoint not written (kept for the next flush): {}", flushed.error().message);
}

awaitable<void> Server::survey_flush_loop() {
  while (!stop_requested_) {
    survey_timer_.expires_after(kSurveyFlushInterval);
    auto [ec] = co_await survey_timer_.async_wait(kTuple);
    if (ec || stop_requested_) co_return;
    co_await run_on(context_->admin_workers, [this] {
      flush_surveys();
      return true;
    });
  }
}

// Beats on through the shutdown (harmless: systemd stops watching once
// STOPPING=1 arrives and bounds the stop by TimeoutStopSec= instead); ends
// when the I/O loop stops.
awaitable<void> Server::heartbeat_loop() {
  for (;;) {
    heartbeat_timer_.expires_after(supervisor_.heartbeat_interval);
    auto [ec] = co_await heartbeat_timer_.async_wait(kTuple);
    if (ec) co_return;
    supervisor_.heartbeat(context_->sessions.size());
  }
}

awaitable<void> Server::shutdown_sequence() {
  spdlog::info("shutting down: {} sessions open", context_->sessions.size());
  boost::system::error_code ignored;
  acceptor_.close(ignored);
  poll_timer_.cancel();
  learning_timer_.cancel();
  revocations_->stop();
  survey_timer_.cancel();
  if (signals_) signals_->cancel(ignored);
  context_->sessions.shut_down_all();
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(context_->config.shutdown_grace_ms) + kCloseMargin;
  asio::steady_timer poll(io_);
  while (context_->sessions.size() > 0 && std::chrono::steady_clock::now() < deadline) {
    poll.expires_after(std::chrono::milliseconds(10));
    co_await poll.async_wait(kTuple);
  }
  if (context_->sessions.size() > 0) {
    spdlog::warn("{} sessions did not close in time; stopping anyway", context_->sessions.size());
    stop_http();
    io_.stop();
    co_return;
  }
  // Positioning kept for robots' reconnects ends here too.
  {
    auto left = std::make_shared<std::atomic<std::size_t>>(0);
    for (const auto& pipeline : context_->continuity.take_parked()) {
      left->fetch_add(1);
      pipeline->finish([left] { left->fetch_sub(1); });
    }
    while (left->load() > 0 && std::chrono::steady_clock::now() < deadline) {
      poll.expires_after(std::chrono::milliseconds(10));
      co_await poll.async_wait(kTuple);
    }
  }
  // Every pipeline has finished and offered what its robot learnt.
  co_await run_on(context_->workers, [this] {
    flush_learnings();
    return true;
  });
  // Every survey session has added its queued frames: all of it goes in.
  co_await run_on(context_->admin_workers, [this] {
    flush_surveys();
    return true;
  });
  spdlog::info("shutdown complete");
  stop_http();
  // With the acceptor closed and every session gone, run() returns.
  io_.stop();
}

}  // namespace vlp::server
