#include "server/session.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <string_view>
#include <tuple>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/bind_cancellation_slot.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>
#include <spdlog/spdlog.h>

#include "proto/conversions.h"
#include "server/admin_session_handler.h"
#include "server/handshake.h"
#include "server/log_fields.h"
#include "server/positioning_handler.h"
#include "server/run_on_pool.h"
#include "server/survey_handler.h"
#include "server/wire_answers.h"
#include "server/wire_replies.h"

namespace vlp::server {
namespace {

namespace asio = boost::asio;
using asio::awaitable;
using asio::use_awaitable;
constexpr auto kTuple = asio::as_tuple(use_awaitable);

std::int64_t unix_ns_now() { return server_time_ns(); }

std::string peer_of(const asio::ip::tcp::socket& socket) {
  boost::system::error_code ec;
  const auto endpoint = socket.remote_endpoint(ec);
  if (ec) return "?";
  return endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
}

// How often the watchdog looks again at least: a deadline set while it
// sleeps (a message's first byte) is enforced within a quarter of itself.
std::chrono::milliseconds watchdog_period(const ServerConfig& config) {
  const auto shortest =
      std::min({config.limits.idle_timeout_ms, config.message_timeout_ms, config.handshake_timeout_ms});
  return std::chrono::milliseconds(std::clamp<std::uint32_t>(shortest / 4, 10, 1000));
}

ReadDeadlineDurations read_deadline_durations(const ServerConfig& config) {
  return ReadDeadlineDurations{std::chrono::milliseconds(config.handshake_timeout_ms),
                               std::chrono::milliseconds(config.message_timeout_ms),
                               std::chrono::milliseconds(config.limits.idle_timeout_ms)};
}

// "10.0.0.5" of a "10.0.0.5:51234" endpoint: wrong credentials are counted per address.
std::string address_of(const asio::ip::tcp::socket& socket) {
  boost::system::error_code ec;
  const auto endpoint = socket.remote_endpoint(ec);
  return ec ? std::string("?") : endpoint.address().to_string();
}

}  // namespace

Session::Session(std::unique_ptr<transport::Transport> transport, Executor strand, ServerContext& context)
    : context_(context),
      transport_(std::move(transport)),
      strand_(std::move(strand)),
      deadlines_(read_deadline_durations(context.config), Clock::now()),
      write_signal_(strand_),
      watchdog_timer_(strand_) {}

Session::~Session() = default;

std::string Session::tag() const { return session_log_tag(id_, peer_, robot_id_); }

void Session::start() {
  asio::ip::tcp::socket& socket = transport_->socket();
  peer_ = peer_of(socket);
  peer_address_ = address_of(socket);
  connected_unix_ns_ = unix_ns_now();
  id_ = context_.sessions.add(weak_from_this());
  context_.metrics.connections_open.fetch_add(1, std::memory_order_relaxed);
  context_.metrics.connections_total.fetch_add(1, std::memory_order_relaxed);
  boost::system::error_code ec;
  socket.set_option(asio::ip::tcp::no_delay(true), ec);  // answers are small and latency-bound
  socket.set_option(asio::socket_base::send_buffer_size(kSocketSendBufferBytes), ec);
  spdlog::debug("{} connected", tag());
  auto self = shared_from_this();
  const auto log_exception = [self](const char* what) {
    return [self, what](std::exception_ptr e) {
      if (!e) return;
      try {
        std::rethrow_exception(e);
      } catch (const std::exception& ex) {
        spdlog::error("{} {} failed: {}", self->tag(), what, ex.what());
      }
      self->close_now();
    };
  };
  asio::co_spawn(strand_, read_loop(), log_exception("reader"));
  asio::co_spawn(strand_, write_loop(), log_exception("writer"));
  asio::co_spawn(strand_, watchdog(), log_exception("watchdog"));
}

// ---- reading -----------------------------------------------------------------

awaitable<bool> Session::secure() {
  // The handshake deadline runs from the accept (the watchdog closes a
  // client that stalls here), and OpenSSL bounds what a client may send
  // before it finishes (transport/tls_settings.h): a TLS handshake costs
  // what any message before a credential may.
  const boost::system::error_code ec = co_await transport_->handshake();
  if (state_.closed()) co_return false;
  if (ec) {
    context_.metrics.tls_handshake_failures.fetch_add(1, std::memory_order_relaxed);
    const std::optional<transport::TlsFailure> failure = transport_->tls_failure(ec);
    spdlog::info("{} TLS handshake failed: {}", tag(), failure ? failure->reason : ec.message());
    close_now();
    co_return false;
  }
  state_.secured();
  if (transport_->kind() == transport::Kind::kTls) spdlog::debug("{} {}", tag(), transport_->describe());
  co_return true;
}

awaitable<void> Session::read_loop() {
  auto self = shared_from_this();
  std::vector<std::uint8_t> buffer(kInitialReadBufferBytes);
  std::size_t begin = 0;
  std::size_t end = 0;
  if (!co_await secure()) co_return;

  // Reads at least `need` bytes past `begin` into the buffer; false on EOF or error.
  const auto fill = [&](std::size_t need) -> awaitable<bool> {
    while (end - begin < need) {
      // Each read offers at least half the buffer: reading into a short
      // tail would split a robot's frame over two or more recv calls.
      if (begin == end) {
        begin = end = 0;
      } else if (begin + need > buffer.size() || buffer.size() - end < buffer.size() / 2) {
        std::memmove(buffer.data(), buffer.data() + begin, end - begin);
        end -= begin;
        begin = 0;
      }
      auto [ec, n] = co_await transport_->read_some(asio::buffer(buffer.data() + end, buffer.size() - end),
                                                    read_cancel_.slot());
      if (ec) {
        if (ec == asio::error::operation_aborted || !state_.reading()) co_return false;
        if (end > begin) {
          // The peer went away (or half-closed) in the middle of a message.
          send_refusal(Refusal{v1::RESULT_CODE_TRUNCATED_MESSAGE,
                               "connection ended " + std::to_string(end - begin) + " bytes into a message", 0, true});
        } else {
          spdlog::debug("{} closed by peer: {}", tag(), ec.message());
          close_now();
        }
        co_return false;
      }
      // Whatever was read belongs to the message being read: its first
      // bytes fix its deadline, later ones do not move it.
      deadlines_.message_started(Clock::now());
      end += n;
    }
    co_return true;
  };

  while (state_.reading()) {
    // Bytes of the next message already here (read with the last one) start it.
    if (end > begin) deadlines_.message_started(Clock::now());
    if (!co_await fill(proto::kHeaderBytes)) break;
    const std::span<const std::uint8_t, proto::kHeaderBytes> header_bytes(buffer.data() + begin, proto::kHeaderBytes);
    const proto::HeaderResult header = proto::parse_header(header_bytes, context_.config.limits.max_message_bytes);
    if (!header.ok) {
      spdlog::warn("{} bad framing: {}", tag(), header.error.message);
      send_refusal(refusal_for(header.error.error, header.error.message));
      break;
    }
    const std::size_t body_bytes = header.header.body_bytes;
    // Before a credential: counted, and refused over 64 KiB before the body is read.
    if (std::optional<Refusal> refusal = budget_.admit(body_bytes)) {
      spdlog::info("{} {} refused before the handshake: {}", tag(), proto::to_string(header.header.type),
                   refusal->message);
      send_refusal(*refusal);
      break;
    }
    begin += proto::kHeaderBytes;
    std::span<const std::uint8_t> body;
    std::vector<std::uint8_t> large_body;
    // Only an authenticated client's messages grow the buffer; before that
    // a body beyond the initial buffer is read into its own, growing vector.
    if (body_bytes > buffer.size() && 2 * body_bytes <= kMaxReadBufferBytes && budget_.is_authenticated()) {
      // Checked against the limits above; the bytes already read move along.
      buffer.resize(std::bit_ceil(2 * body_bytes));
    }
    if (body_bytes <= buffer.size()) {
      if (!co_await fill(body_bytes)) break;
      body = {buffer.data() + begin, body_bytes};
      begin += body_bytes;
    } else {
      // Allocated only now, after the header passed its length checks, and
      // grown as bytes arrive: a declared size alone costs nothing.
      std::size_t have = end - begin;
      large_body.resize(std::min(body_bytes, std::max(have, kFirstLargeBodyBytes)));
      std::memcpy(large_body.data(), buffer.data() + begin, have);
      begin = end = 0;
      boost::system::error_code ec;
      while (have < body_bytes) {
        if (have == large_body.size()) large_body.resize(std::min(body_bytes, 2 * large_body.size()));
        std::size_t n = 0;
        std::tie(ec, n) = co_await transport_->read_some(
            asio::buffer(large_body.data() + have, large_body.size() - have), read_cancel_.slot());
        if (ec) break;
        have += n;
      }
      if (ec) {
        if (ec != asio::error::operation_aborted && state_.reading()) {
          send_refusal(Refusal{v1::RESULT_CODE_TRUNCATED_MESSAGE,
                               "connection ended " + std::to_string(proto::kHeaderBytes + have) +
                                   " bytes into a message of " + std::to_string(proto::kHeaderBytes + body_bytes),
                               0, true});
        }
        break;
      }
      body = large_body;
    }
    deadlines_.message_finished(Clock::now());
    const Clock::time_point received = Clock::now();
    const std::int64_t received_ns = server_time_ns();
    const proto::MessageType type = header.header.type;
    ParsedClientMessage parsed;
    if (body.size() > kMaxBodyBytesParsedOnIoThread) {
      // Large bodies (map uploads, only ever after a credential) are parsed
      // on the pool: tens of milliseconds here would hold up every robot.
      const auto parse = [type, body] { return parse_client_message(type, body); };
      parsed = co_await run_on(context_.workers, parse);
      if (state_.ending()) break;
    } else {
      parsed = parse_client_message(type, body);
    }
    co_await handle(type, std::move(parsed), received, received_ns);
    if (begin == end) begin = end = 0;
  }
}

void Session::enforce_read_deadline(ReadDeadline expired) {
  const auto limit_ms = std::to_string(deadlines_.duration(expired).count());
  if (expired != ReadDeadline::kNone && state_.phase() == SessionPhase::kSecuring) {
    context_.metrics.tls_handshake_failures.fetch_add(1, std::memory_order_relaxed);
    spdlog::info("{} TLS handshake not finished within {} ms of connecting; closing", tag(), limit_ms);
    close_now();
    return;
  }
  switch (expired) {
    case ReadDeadline::kHandshake:
      spdlog::info("{} no credential accepted within {} ms of connecting; closing", tag(), limit_ms);
      send_refusal(Refusal{v1::RESULT_CODE_HANDSHAKE_REQUIRED,
                           "no Hello or AdminRequest with an accepted credential within " + limit_ms +
                               " ms of connecting (handshake_timeout_ms)",
                           0, true});
      break;
    case ReadDeadline::kMessage:
      spdlog::info("{} a message did not arrive whole within {} ms of its first byte; closing", tag(), limit_ms);
      send_refusal(Refusal{v1::RESULT_CODE_TRUNCATED_MESSAGE,
                           "message did not arrive whole within " + limit_ms +
                               " ms of its first byte (message_timeout_ms)",
                           0, true});
      break;
    case ReadDeadline::kIdle:
      spdlog::info("{} idle for {} ms; closing", tag(), limit_ms);
      send_refusal(Refusal{v1::RESULT_CODE_IDLE_TIMEOUT, "nothing received for " + limit_ms + " ms", 0, true});
      break;
    case ReadDeadline::kNone: break;
  }
}

awaitable<void> Session::watchdog() {
  auto self = shared_from_this();
  const auto period = watchdog_period(context_.config);
  while (!state_.closed()) {
    // Until the earliest deadline; at least every `period`, to see one set
    // since (a message's first byte) that is earlier than what it slept for.
    const auto now = Clock::now();
    Clock::time_point wake = std::min(now + period, state_.write_deadline());
    if (state_.reading()) wake = std::min(wake, deadlines_.next());
    watchdog_timer_.expires_at(wake);
    co_await watchdog_timer_.async_wait(kTuple);
    if (state_.closed()) break;
    const auto woke = Clock::now();
    if (woke >= state_.write_deadline()) {
      spdlog::warn("{} write made no progress for {} s; closing", tag(), kWriteTimeout.count());
      close_now();
      break;
    }
    if (state_.reading()) enforce_read_deadline(deadlines_.expired(woke));
  }
}

// ---- dispatch ------------------------------------------------------------------

awaitable<void> Session::handle(proto::MessageType type, ParsedClientMessage parsed, Clock::time_point received,
                                std::int64_t received_ns) {
  const MessageAction action = state_.message_read(type);
  if (action == MessageAction::kDiscard) co_return;
  if (state_.phase() == SessionPhase::kHandshaking) {
    co_await handle_before_handshake(type, action, parsed, received_ns);
    co_return;
  }
  if (auto* refusal = std::get_if<Refusal>(&parsed)) {
    spdlog::debug("{} refused {}: {}", tag(), proto::to_string(type), refusal->message);
    send_refusal(*refusal);
    co_return;
  }
  ClientMessage& message = std::get<ClientMessage>(parsed);
  switch (action) {
    case MessageAction::kAnswerPing: handle_ping(std::get<v1::Ping>(message), received_ns); break;
    case MessageAction::kLogPeerError: {
      const v1::Error& error = std::get<v1::Error>(message);
      spdlog::info("{} peer reported error {}: {}", tag(), v1::ResultCode_Name(error.code()), error.message());
      break;
    }
    case MessageAction::kRefuseRobotOnAdmin:
      send_refusal(Refusal{v1::RESULT_CODE_HANDSHAKE_REQUIRED,
                           std::string("a ") + proto::to_string(type) +
                               " on an admin connection; robot messages need a connection that starts with Hello",
                           0, false});
      break;
    case MessageAction::kRefuseSecondHello:
      send_refusal(Refusal{v1::RESULT_CODE_ALREADY_HANDSHAKEN, "a second Hello on a robot session", 0, false});
      break;
    case MessageAction::kRefuseAdminOnRobot:
      send_refusal(Refusal{v1::RESULT_CODE_PERMISSION_DENIED,
                           "admin requests need their own connection, not a robot session", 0, false});
      break;
    case MessageAction::kToHandler: co_await handler_->on_message(message, received); break;
    case MessageAction::kIgnore:
    case MessageAction::kDiscard:
    case MessageAction::kHello:
    case MessageAction::kAdminCredential:
    case MessageAction::kBeforeHandshake: break;  // a Pong; the rest only before the handshake
  }
}

awaitable<void> Session::handle_before_handshake(proto::MessageType type, MessageAction action,
                                                 ParsedClientMessage& parsed, std::int64_t received_ns) {
  // The budget counted this message when its header came; the reply to the
  // last one it allows is fatal unless the message authenticates.
  if (auto* refusal = std::get_if<Refusal>(&parsed)) {
    spdlog::debug("{} refused {} before the handshake: {}", tag(), proto::to_string(type), refusal->message);
    refusal->fatal = refusal->fatal || budget_.exhausted();
    send_refusal(*refusal);
    co_return;
  }
  ClientMessage& message = std::get<ClientMessage>(parsed);
  if (action == MessageAction::kHello) {
    co_await handle_hello(std::get<v1::Hello>(message));
    co_return;
  }
  if (action == MessageAction::kAdminCredential) {
    co_await handle_admin_credential(message);
    co_return;
  }
  const bool fatal = budget_.exhausted();
  if (auto* ping = std::get_if<v1::Ping>(&message)) {
    handle_ping(*ping, received_ns);
    if (!fatal) co_return;
  } else if (std::holds_alternative<v1::Pong>(message) && !fatal) {
    co_return;
  } else if (auto* error = std::get_if<v1::Error>(&message)) {
    spdlog::info("{} peer reported error {} before the handshake: {}", tag(), v1::ResultCode_Name(error->code()),
                 error->message());
    if (!fatal) co_return;
  }
  send_refusal(Refusal{v1::RESULT_CODE_HANDSHAKE_REQUIRED,
                       std::string("a ") + proto::to_string(type) +
                           " before Hello; the first message must be Hello (robot) or AdminRequest (admin)" +
                           (fatal ? "; " + std::to_string(budget_.messages()) +
                                        " messages without an accepted credential, the limit"
                                  : ""),
                       0, fatal});
}

void Session::authenticated() {
  budget_.authenticated();
  deadlines_.authenticated();
}

std::optional<Refusal> Session::credential_locked_out(const char* what) {
  const std::optional<CredentialThrottle::Lockout> lockout =
      context_.credential_throttle.locked_out(peer_address_, Clock::now());
  if (!lockout) return std::nullopt;
  const auto wait_ms = std::chrono::duration_cast<std::chrono::milliseconds>(lockout->wait).count() + 1;
  spdlog::log(lockout->first ? spdlog::level::warn : spdlog::level::debug,
              "{} {} not checked: {} has failed {} credentials lately; it may try again in {} ms{}", tag(), what,
              peer_address_, context_.config.credential_throttle.max_failures_per_address, wait_ms,
              lockout->first ? " (further refusals of this lockout are logged at debug)" : "");
  return Refusal{v1::RESULT_CODE_AUTHENTICATION_FAILED,
                 std::string(what) + " credentials not checked: too many wrong credentials from " + peer_address_ +
                     " lately; try again in " + std::to_string(wait_ms) + " ms",
                 0, true};
}

awaitable<bool> Session::credential_failed(const char* what) {
  const bool last = budget_.credential_failed();
  const Clock::duration delay =
      context_.credential_throttle.failed(peer_address_, budget_.credential_failures(), Clock::now());
  const auto delay_ms = std::chrono::duration_cast<std::chrono::milliseconds>(delay).count();
  spdlog::warn("{} wrong {} credentials ({} on this connection{}); answered after {} ms", tag(), what,
               budget_.credential_failures(), last ? ", the last it may try" : "", delay_ms);
  // The reader waits with the reply: this connection tries nothing else
  // meanwhile, and the handshake deadline still runs.
  asio::steady_timer timer(strand_);
  timer.expires_after(delay);
  co_await timer.async_wait(kTuple);
  co_return last || budget_.exhausted();
}

void Session::not_idle() { deadlines_.not_idle(Clock::now()); }

void Session::handle_ping(const v1::Ping& ping, std::int64_t received_ns) {
  v1::Pong pong;
  pong.set_nonce(ping.nonce());
  pong.set_client_send_ns(ping.client_send_ns());
  pong.set_server_receive_ns(received_ns);
  pong.set_server_send_ns(server_time_ns());
  enqueue(encode_reply(proto::MessageType::kPong, pong));
}

// ---- handshake and admin ---------------------------------------------------------

std::shared_ptr<AnswerSink> Session::answer_sink(AnswerTaps taps) {
  // The pipelines' answers reach the socket through the session, which they
  // must not keep alive: the sink holds it weakly.
  return std::make_shared<WireAnswers>(std::static_pointer_cast<ReplySink>(shared_from_this()), context_.metrics,
                                       std::move(taps));
}

void Session::refuse_hello(const Refusal& refusal) {
  context_.metrics.count_error(refusal.code);
  spdlog::info("{} handshake refused ({}): {}", tag(), v1::ResultCode_Name(refusal.code), refusal.message);
  v1::HelloReply reply;
  reply.set_result(refusal.code);
  reply.set_message(refusal.message);
  reply.set_server_time_ns(server_time_ns());
  close_after(encode_reply(proto::MessageType::kHelloReply, reply));
}

awaitable<void> Session::handle_hello(const v1::Hello& hello) {
  if (std::optional<Refusal> locked = credential_locked_out("Hello")) {
    refuse_hello(*locked);
    co_return;
  }
  std::variant<AcceptedHello, Refusal> checked = check_hello(hello, context_.config.default_sync_policy);
  if (auto* refusal = std::get_if<Refusal>(&checked)) {
    refuse_hello(*refusal);
    co_return;
  }
  AcceptedHello accepted = std::move(std::get<AcceptedHello>(checked));
  // Credentials before the building is looked at; the store is disk I/O.
  // The handshake deadline runs on meanwhile.
  const auto admit = [this, &hello, &accepted] {
    return context_.authenticator->admit_robot(hello.credentials(), accepted.building, accepted.mode);
  };
  Authentication admitted = co_await run_on(context_.workers, admit);
  if (state_.ending()) co_return;
  if (auto* refusal = std::get_if<Refusal>(&admitted)) {
    // A refused Hello always closes; a wrong credential first waits its delay.
    if (refusal->code == v1::RESULT_CODE_AUTHENTICATION_FAILED) co_await credential_failed("Hello");
    if (!state_.ending()) refuse_hello(*refusal);
    co_return;
  }
  const Principal& principal = std::get<Principal>(admitted);
  if (!principal.key_id.empty() && !context_.sessions.attach_credential(id_, principal.key_id)) {
    refuse_hello(Refusal{v1::RESULT_CODE_AUTHENTICATION_FAILED,
                         "credential '" + principal.name + "' has been revoked", 0, true});
    co_return;
  }
  // The credential is accepted (the building is looked up next): no
  // handshake deadline or budget from here.
  authenticated();
  // The registry may ask the store (disk I/O): on the pool, not here.
  const std::string building = accepted.building;
  const bool survey = accepted.mode == v1::SESSION_MODE_SURVEY;
  // What this robot learnt in earlier sessions, read in the same trip.
  std::optional<RobotLearning> learning;
  const auto find_building = [this, &building, &accepted, &learning, survey] {
    if (!survey && accepted.load_learning) {
      Expected<std::optional<RobotLearning>> stored = context_.maps.source_load_learning(building, accepted.robot_id);
      if (stored) {
        learning = std::move(*stored);
      } else {
        spdlog::warn("{} robot {}: its stored learning cannot be read, it starts afresh: {}", tag(),
                     accepted.robot_id, stored.error().message);
      }
    }
    return context_.maps.find(building);
  };
  std::shared_ptr<BuildingMapSlot> slot = co_await run_on(context_.workers, find_building);
  // A shutdown that came meanwhile stopped the handshake: it closes the connection.
  if (!state_.reading()) co_return;
  if (!slot && !survey) {
    refuse_hello(Refusal{v1::RESULT_CODE_UNKNOWN_BUILDING, "building '" + building + "' has no map on this server", 0,
                         true});
    co_return;
  }
  const char* learning_use = "none";  // for the log line below
  std::string welcome = "welcome";
  std::unique_ptr<SessionHandler> handler;
  if (survey) {
    // A survey is how a building gets its first map: no map needed.
    auto started = SurveyHandler::start(context_, *this, accepted, principal, hello.credentials(), id_, answer_sink());
    if (auto* refusal = std::get_if<Refusal>(&started)) {
      refuse_hello(*refusal);
      co_return;
    }
    welcome = std::get<std::unique_ptr<SurveyHandler>>(started)->welcome();
    handler = std::move(std::get<std::unique_ptr<SurveyHandler>>(started));
  } else {
    learning_use = !accepted.store_learning ? "ephemeral"
                   : !accepted.load_learning ? "fresh"
                   : learning                ? "continued"
                                             : "new";
    PositioningHandler::Start start;
    start.session_id = id_;
    start.connected_unix_ns = connected_unix_ns_;
    start.accepted = &accepted;
    start.principal = &principal;
    start.slot = slot;
    start.learning = std::move(learning);
    start.make_sink = [this](AnswerTaps taps) { return answer_sink(std::move(taps)); };
    start.taken_over = [weak = weak_from_this()] {
      if (auto self = weak.lock()) asio::post(self->strand_, [self] { self->release_pipeline(); });
    };
    auto started = PositioningHandler::start(context_, *this, std::move(start));
    if (auto* refusal = std::get_if<Refusal>(&started)) {
      refuse_hello(*refusal);
      co_return;
    }
    handler = std::move(std::get<std::unique_ptr<PositioningHandler>>(started));
  }
  state_.pipeline_started();
  {
    std::lock_guard lock(info_mutex_);
    handler_ = std::move(handler);
    robot_id_ = accepted.robot_id;
    building_ = accepted.building;
    sync_policy_ = proto::ToProto(accepted.sync_policy);
    mode_ = accepted.mode;
    if (principal.kind == Principal::Kind::kCredential) credential_name_ = principal.name;
  }
  state_.authenticated(survey ? SessionRole::kSurveying : SessionRole::kPositioning);
  context_.metrics.robot_sessions_open.fetch_add(1, std::memory_order_relaxed);

  const std::uint64_t map_version = slot ? slot->current().version : 0;
  v1::HelloReply reply;
  reply.set_result(v1::RESULT_CODE_OK);
  reply.set_message(welcome);
  reply.set_session_id(std::to_string(id_));
  reply.set_map_version(map_version);
  v1::Limits* limits = reply.mutable_limits();
  limits->set_max_message_bytes(context_.config.limits.max_message_bytes);
  limits->set_max_crop_pixels(context_.config.limits.max_crop_pixels);
  limits->set_max_crops_per_frame(context_.config.limits.max_crops_per_frame);
  limits->set_max_frames_in_flight(context_.config.limits.max_frames_in_flight);
  limits->set_idle_timeout_ms(context_.config.limits.idle_timeout_ms);
  reply.set_server_time_ns(server_time_ns());
  enqueue(encode_reply(proto::MessageType::kHelloReply, reply));
  spdlog::info("{} robot session in '{}' (map version {}, sync {}, mode {}, learning {}, client '{}')", tag(),
               building_, map_version, to_string(accepted.sync_policy), v1::SessionMode_Name(mode_),
               learning_use, hello.client_version());
}

void Session::release_pipeline() {
  if (!state_.taken_over()) return;
  context_.metrics.robot_sessions_replaced.fetch_add(1, std::memory_order_relaxed);
  context_.metrics.count_error(v1::RESULT_CODE_SESSION_REPLACED);
  spdlog::info("{} replaced: the robot continues on a new connection", tag());
  stop_reading();
  close_after(encode_error(v1::RESULT_CODE_SESSION_REPLACED,
                           "robot '" + robot_id_ + "' continues on a new connection", 0, true));
}

awaitable<void> Session::handle_admin_credential(ClientMessage& message) {
  const v1::AdminRequest& request = std::get<v1::AdminRequest>(message);
  const auto refuse = [this, &request](const Refusal& refusal, bool fatal) {
    context_.metrics.count_error(refusal.code);
    v1::AdminReply reply;
    reply.set_request_id(request.request_id());
    reply.set_result(refusal.code);
    reply.set_message(refusal.message);
    std::vector<std::uint8_t> encoded = encode_reply(proto::MessageType::kAdminReply, reply);
    if (fatal) {
      close_after(std::move(encoded));
    } else {
      enqueue(std::move(encoded));
    }
  };
  if (std::optional<Refusal> locked = credential_locked_out("AdminRequest")) {
    refuse(*locked, true);
    co_return;
  }
  // Who sent it, before this becomes an admin connection: a stored
  // credential is a store read, so on the positioning pool (a short one),
  // not the admin pool, where a survey solve could hold it past the
  // handshake deadline. A wrong credential never reaches the admin pool.
  const auto identify = [this, &request] { return context_.authenticator->identify_admin(request.credentials()); };
  Authentication who = co_await run_on(context_.workers, identify);
  if (state_.ending()) co_return;
  if (auto* refusal = std::get_if<Refusal>(&who)) {
    if (refusal->code != v1::RESULT_CODE_AUTHENTICATION_FAILED) {
      // A credential that is no admin's (the shared robot token), or a store
      // that cannot be read: not a guess, but no admin connection either.
      refuse(*refusal, budget_.exhausted());
      co_return;
    }
    const bool last = co_await credential_failed("AdminRequest");
    if (state_.ending()) co_return;
    refuse(Refusal{refusal->code,
                   refusal->message +
                       std::string(last ? "; too many wrong credentials on this connection, closing" : ""),
                   0, last},
           last);
    co_return;
  }
  // A shutdown that came meanwhile stopped the handshake: it closes the connection.
  if (!state_.authenticated(SessionRole::kAdmin)) co_return;
  authenticated();
  {
    std::lock_guard lock(info_mutex_);
    SessionLink& link = *this;  // a private base: converted here, not inside make_unique
    handler_ = std::make_unique<AdminSessionHandler>(context_, link);
  }
  co_await handler_->on_message(message, Clock::now());
}

// ---- writing -------------------------------------------------------------------

void Session::send_refusal(const Refusal& refusal) {
  context_.metrics.count_error(refusal.code);
  if (refusal.fatal) {
    close_after(encode_error(refusal));
  } else {
    enqueue(encode_error(refusal));
  }
}

void Session::deliver(std::vector<std::uint8_t> encoded_frame) {
  const auto try_send = [this](std::span<const std::uint8_t> bytes) { return transport_->try_write_now(bytes); };
  // One hand-over to the strand per batch; later answers join the batch.
  if (handoff_.offer(std::move(encoded_frame), try_send) == AnswerHandoff::Offered::kFirstHandedOff) {
    asio::post(strand_, [self = shared_from_this()] {
      if (self->adopt_handed_off()) self->wake_writer();
    });
  }
}

bool Session::adopt_handed_off() {
  for (auto& encoded : handoff_.take()) {
    if (!push_outgoing(std::move(encoded))) return false;
  }
  return !state_.closed();
}

bool Session::push_outgoing(std::vector<std::uint8_t> encoded) {
  if (state_.closed()) return false;
  if (outgoing_.size() >= kMaxOutgoingMessages || outgoing_bytes_ + encoded.size() > kMaxOutgoingBytes) {
    spdlog::warn("{} is not reading its replies ({} messages, {} bytes queued); closing", tag(), outgoing_.size(),
                 outgoing_bytes_);
    close_now();
    return false;
  }
  outgoing_bytes_ += encoded.size();
  outgoing_.push_back(std::move(encoded));
  return true;
}

void Session::enqueue(std::vector<std::uint8_t> encoded) {
  // Answers handed off before this message go out before it.
  if (adopt_handed_off() && push_outgoing(std::move(encoded))) wake_writer();
}

void Session::wake_writer() { write_signal_.cancel(); }

void Session::close_after(std::vector<std::uint8_t> last) {
  switch (state_.close_after()) {
    case SessionState::CloseAfter::kIgnored: return;
    case SessionState::CloseAfter::kCloseNow: close_now(); return;  // no TLS yet: nothing the client could read
    case SessionState::CloseAfter::kQueueLast: break;
  }
  enqueue(std::move(last));
  stop_reading();
  wake_writer();
}

void Session::stop_reading() { read_cancel_.emit(asio::cancellation_type::terminal); }

awaitable<void> Session::write_loop() {
  auto self = shared_from_this();
  std::vector<std::vector<std::uint8_t>> batch;
  std::vector<asio::const_buffer> buffers;
  batch.reserve(kMaxWriteBatchMessages);
  buffers.reserve(kMaxWriteBatchMessages);
  while (!state_.closed()) {
    if (outgoing_.empty()) {
      if (state_.ending()) break;
      // Direct sends may start only once every handed-off answer is out;
      // some may be waiting there for a post that has not run yet.
      if (!handoff_.open_direct()) {
        adopt_handed_off();
        continue;
      }
      write_signal_.expires_at(Clock::time_point::max());
      co_await write_signal_.async_wait(kTuple);
      continue;
    }
    batch.clear();
    buffers.clear();
    while (!outgoing_.empty() && batch.size() < kMaxWriteBatchMessages) {
      outgoing_bytes_ -= outgoing_.front().size();
      batch.push_back(std::move(outgoing_.front()));
      outgoing_.pop_front();
      buffers.emplace_back(asio::buffer(batch.back()));
    }
    state_.write_started(Clock::now() + kWriteTimeout);
    auto [ec, n] = co_await transport_->write(buffers);
    state_.write_done();
    if (ec) {
      if (!state_.closed()) spdlog::debug("{} write failed: {}", tag(), ec.message());
      break;
    }
  }
  close_now();
}

void Session::close_now() {
  if (!state_.close()) return;
  handoff_.close();  // waits out a direct send in progress
  stop_reading();
  transport_->close();
  write_signal_.cancel();
  watchdog_timer_.cancel();
  outgoing_.clear();
  outgoing_bytes_ = 0;
  context_.sessions.remove(id_);
  context_.metrics.connections_open.fetch_sub(1, std::memory_order_relaxed);
  if (state_.role() == SessionRole::kPositioning || state_.role() == SessionRole::kSurveying) {
    context_.metrics.robot_sessions_open.fetch_sub(1, std::memory_order_relaxed);
  }
  if (handler_) handler_->on_closed(state_.pipeline());
  spdlog::debug("{} closed", tag());
}

// ---- shutdown ------------------------------------------------------------------

void Session::shut_down() {
  asio::post(strand_, [self = shared_from_this()] {
    const SessionState::Shutdown shutdown = self->state_.shutdown();
    if (shutdown == SessionState::Shutdown::kIgnored) return;
    self->stop_reading();
    if (shutdown == SessionState::Shutdown::kCloseNow) {
      self->close_now();  // no TLS yet: nothing the client could read
      return;
    }
    asio::co_spawn(self->strand_, self->graceful_close(shutdown), [self](std::exception_ptr e) {
      if (e) self->close_now();
    });
  });
}

awaitable<void> Session::graceful_close(SessionState::Shutdown shutdown) {
  auto self = shared_from_this();
  if (shutdown == SessionState::Shutdown::kFinishPipeline) {
    const auto finished = [self] { asio::post(self->strand_, [self] { self->state_.pipeline_finished(); }); };
    if (!handler_->finish(finished)) state_.pipeline_finished();  // nothing to wait for
  }
  if (state_.awaiting_pipeline()) {
    const auto deadline = Clock::now() + std::chrono::milliseconds(context_.config.shutdown_grace_ms);
    asio::steady_timer poll(strand_);
    while (state_.awaiting_pipeline() && !state_.closed() && Clock::now() < deadline) {
      poll.expires_after(std::chrono::milliseconds(5));
      co_await poll.async_wait(kTuple);
    }
    if (state_.awaiting_pipeline()) {
      spdlog::warn("{} {} frames still unanswered after the {} ms shutdown grace", tag(),
                   handler_->unanswered_frames(), context_.config.shutdown_grace_ms);
    }
  }
  context_.metrics.count_error(v1::RESULT_CODE_SHUTTING_DOWN);
  close_after(encode_error(v1::RESULT_CODE_SHUTTING_DOWN, "server is shutting down", 0, true));
}

void Session::end_for_revoked_credential(std::string message) {
  asio::post(strand_, [self = shared_from_this(), message = std::move(message)] {
    if (self->state_.ending()) return;
    spdlog::info("{} {}", self->tag(), message);
    self->send_refusal(Refusal{v1::RESULT_CODE_AUTHENTICATION_FAILED, message, 0, true});
  });
}

// ---- admin listing -----------------------------------------------------------------

bool Session::describe(v1::SessionInfo& out) const {
  std::lock_guard lock(info_mutex_);
  if (!handler_ || !handler_->describe(out)) return false;
  out.set_session_id(std::to_string(id_));
  out.set_robot_id(robot_id_);
  out.set_building(building_);
  out.set_peer(peer_);
  out.set_connected_unix_ns(connected_unix_ns_);
  out.set_sync_policy(sync_policy_);
  out.set_mode(mode_);
  out.set_credential(credential_name_);
  return true;
}

}  // namespace vlp::server
