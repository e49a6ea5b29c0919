#include "sdk/src/network_link.h"

#include <array>
#include <chrono>
#include <deque>
#include <optional>
#include <random>
#include <thread>
#include <vector>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/connect.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/experimental/awaitable_operators.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>

#include "proto/encode_message.h"
#include "proto/framing.h"
#include "sdk/src/connection_state_machine.h"
#include "sdk/src/result_mapping.h"
#include "sdk/src/wire_messages.h"
#include "transport/make_transport.h"

namespace vlp::sdk::internal {

namespace asio = boost::asio;
using asio::ip::tcp;
using namespace asio::experimental::awaitable_operators;

namespace {

constexpr auto kUseTuple = asio::as_tuple(asio::use_awaitable);
constexpr std::size_t kReadChunkBytes = 64 * 1024;
// Control messages (Pong answers to server Pings) waiting for the writer.
constexpr std::size_t kMaxQueuedControlMessages = 16;
// Written again after a reconnect (positioning sessions): the frames written
// and not yet answered, at most this many...
constexpr std::size_t kMaxResentFrames = 64;
// ...and the samples written from kResentSampleSpanNs before the oldest of
// those frames on (before the newest sample when none waits), at most
// kMaxResentSamples: what the new session needs to match those frames with
// yaw and odometry around their rows.
constexpr std::int64_t kResentSampleSpanNs = 1'000'000'000;
constexpr std::size_t kMaxResentSamples = 1024;
constexpr const char* kClientVersion = "vlp-sdk/0.1.0";

std::int64_t steady_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

std::optional<HostPort> parse_endpoint(const std::string& endpoint) {
  HostPort out;
  std::size_t colon = 0;
  if (!endpoint.empty() && endpoint.front() == '[') {
    const std::size_t close = endpoint.find(']');
    if (close == std::string::npos || close + 1 >= endpoint.size() || endpoint[close + 1] != ':') return std::nullopt;
    out.host = endpoint.substr(1, close - 1);
    colon = close + 1;
  } else {
    colon = endpoint.rfind(':');
    if (colon == std::string::npos) return std::nullopt;
    out.host = endpoint.substr(0, colon);
    if (out.host.find(':') != std::string::npos) return std::nullopt;  // bare IPv6 needs brackets
  }
  out.port = endpoint.substr(colon + 1);
  if (out.host.empty() || out.port.empty() || out.port.size() > 5) return std::nullopt;
  for (char c : out.port) {
    if (c < '0' || c > '9') return std::nullopt;
  }
  const int port = std::stoi(out.port);
  if (port < 1 || port > 65535) return std::nullopt;
  return out;
}

struct NetworkLink::Impl {
  Impl(const ClientConfig& config, std::shared_ptr<transport::TlsContext> tls_context, Outbox& outbox_ref,
       ServerLimits& limits_ref, LinkCounters& counters_ref, LinkCallbacks callbacks_in)
      : endpoints(config.endpoints),
        tls(std::move(tls_context)),
        tls_server_name(config.tls.server_name),
        hello(make_hello(config, kClientVersion, new_resume_token())),
        connect_timeout(config.connect_timeout),
        ping_interval(config.ping_interval),
        receive_timeout(config.receive_timeout),
        sample_hold(config.sample_hold),
        resend_after_reconnect(config.mode == SessionMode::kPositioning),
        clock(config.clock_ns ? config.clock_ns : std::function<std::int64_t()>(steady_now_ns)),
        outbox(outbox_ref),
        limits(limits_ref),
        counters(counters_ref),
        callbacks(std::move(callbacks_in)),
        machine(Backoff(config.reconnect_backoff_min, config.reconnect_backoff_max, std::random_device{}())),
        resolver(io),
        deadline(io),
        backoff_timer(io),
        writer_signal(io),
        stop_flush_timer(io) {}

  // --- configuration (read-only after construction) ---
  const std::vector<std::string> endpoints;
  const std::shared_ptr<transport::TlsContext> tls;  // null: plain TCP
  const std::string tls_server_name;                 // empty: each endpoint's host
  const vlp::v1::Hello hello;
  const std::chrono::milliseconds connect_timeout;
  const std::chrono::milliseconds ping_interval;
  const std::chrono::milliseconds receive_timeout;
  const std::chrono::milliseconds sample_hold;
  // A survey keeps what it was sent; only positioning sessions start afresh.
  const bool resend_after_reconnect;
  const std::function<std::int64_t()> clock;
  Outbox& outbox;
  ServerLimits& limits;
  LinkCounters& counters;
  const LinkCallbacks callbacks;

  // --- network thread only ---
  asio::io_context io;
  ConnectionStateMachine machine;
  // The connection being made or used; a new one per attempt (a TLS
  // stream cannot be reused).
  std::unique_ptr<transport::Transport> connection;
  tcp::resolver resolver;
  asio::steady_timer deadline;
  asio::steady_timer backoff_timer;
  asio::steady_timer writer_signal;
  asio::steady_timer stop_flush_timer;
  proto::FrameSplitter splitter;
  std::vector<proto::FrameSplitter::Message> early_messages;  // arrived with the HelloReply
  std::deque<WireBytes> control;
  // A session that ends loses the frames the server had not answered yet
  // (and, if the server restarted, the yaw it had). The next session gets
  // them again, ahead of the outbox, so every frame is answered with the
  // yaw and odometry around it (issue 12: answers that do not depend on a
  // reconnect). Both in the order they were first written.
  std::deque<OutgoingMessage> unanswered_frames;
  std::deque<OutgoingMessage> recent_samples;
  bool ping_due = false;
  std::uint64_t ping_nonce = 0;
  std::chrono::steady_clock::time_point last_receive;
  bool stopping = false;
  bool session_running = false;
  // stop() during a session: held samples are written first (see shutdown()).
  bool flush_before_end = false;
  std::uint64_t attempt_serial = 0;
  bool attempt_timed_out = false;
  // Why the running session ended; the first reason wins.
  std::optional<std::pair<Result, std::string>> session_end;

  mutable std::mutex clock_mutex;
  ClockOffsetEstimator clock_offset;

  std::thread thread;

  void announce(const std::optional<ConnectionStatus>& status) {
    if (status && callbacks.on_status) callbacks.on_status(*status);
  }

  void close_transport() {
    if (connection) connection->close();
  }

  // A read or handshake error as the attempt's or session's end: a TLS
  // refusal is told apart from a dropped connection, with its reason.
  std::pair<Result, std::string> failure(const boost::system::error_code& error, const std::string& what) const {
    if (std::optional<transport::TlsFailure> tls_failure = connection->tls_failure(error)) {
      return {tls_failure->certificate ? Result::kCertificateRejected : Result::kTlsFailed,
              what + ": " + tls_failure->reason};
    }
    return {Result::kConnectionFailed, what + ": " + error.message()};
  }

  void end_session(Result result, std::string message) {
    if (!session_end) session_end.emplace(result, std::move(message));
    close_transport();  // wakes the reader and the writer
    writer_signal.cancel();
    stop_flush_timer.cancel();
  }

  asio::awaitable<void> main_loop() {
    while (!stopping) {
      for (std::size_t i = 0; i < endpoints.size() && !stopping; ++i) {
        announce(machine.begin_attempt(endpoints[i]));
        auto [result, message] = co_await connect_and_handshake(endpoints[i]);
        if (stopping) break;
        if (result != Result::kOk) {
          announce(machine.attempt_failed(result, message, i + 1 == endpoints.size()));
          continue;
        }
        counters.connects.fetch_add(1, std::memory_order_relaxed);
        co_await run_session();
        if (stopping) break;
        const auto& [end_result, end_message] = *session_end;
        announce(machine.session_ended(end_result, end_message));
        announce(machine.wait());
        break;  // a session ran: back off, then start again from the first endpoint
      }
      if (stopping) break;
      backoff_timer.expires_after(machine.retry_in());
      co_await backoff_timer.async_wait(kUseTuple);
    }
    close_transport();
    announce(machine.stop());
  }

  asio::awaitable<std::pair<Result, std::string>> connect_and_handshake(const std::string& endpoint) {
    close_transport();
    splitter = proto::FrameSplitter();
    early_messages.clear();
    control.clear();
    ping_due = false;
    session_end.reset();

    const auto host_port = parse_endpoint(endpoint);
    if (!host_port) co_return std::pair{Result::kInvalidArgument, "endpoint \"" + endpoint + "\" is not host:port"};

    // One deadline for resolve + connect + handshake: it cancels whatever
    // is pending when it fires.
    // The serial guards against a deadline that expired just as the attempt
    // finished: its handler is already queued and must not close the next
    // attempt's socket.
    const std::uint64_t serial = ++attempt_serial;
    attempt_timed_out = false;
    deadline.expires_after(connect_timeout);
    deadline.async_wait([this, serial](boost::system::error_code ec) {
      if (ec || serial != attempt_serial || stopping) return;
      attempt_timed_out = true;
      resolver.cancel();
      close_transport();
    });
    auto result = co_await connect_and_handshake_steps(endpoint, *host_port);
    deadline.cancel();
    ++attempt_serial;
    if (attempt_timed_out && result.first != Result::kOk) {
      result = {Result::kTimeout, endpoint + ": no handshake within " + std::to_string(connect_timeout.count()) + " ms"};
    }
    co_return result;
  }

  asio::awaitable<std::pair<Result, std::string>> connect_and_handshake_steps(const std::string& endpoint,
                                                                              const HostPort& host_port) {
    auto made = transport::make_client_transport(
        tcp::socket(io), tls, tls_server_name.empty() ? host_port.host : tls_server_name);
    if (!made) co_return std::pair{Result::kInvalidArgument, endpoint + ": " + made.error().message};
    connection = std::move(*made);
    auto [resolve_error, results] = co_await resolver.async_resolve(host_port.host, host_port.port, kUseTuple);
    if (resolve_error) co_return std::pair{Result::kConnectionFailed, "resolve " + endpoint + ": " + resolve_error.message()};
    auto [connect_error, peer] = co_await asio::async_connect(connection->socket(), results, kUseTuple);
    if (connect_error) co_return std::pair{Result::kConnectionFailed, "connect " + endpoint + ": " + connect_error.message()};
    boost::system::error_code ignored;
    connection->socket().set_option(tcp::no_delay(true), ignored);
    if (const boost::system::error_code tls_error = co_await connection->handshake()) {
      co_return failure(tls_error, "TLS handshake with " + endpoint);
    }

    auto hello_bytes = proto::encode_message(proto::MessageType::kHello, hello, proto::kDefaultMaxBodyBytes);
    if (!hello_bytes.ok()) co_return std::pair{Result::kInvalidArgument, hello_bytes.error().message};
    const std::array<asio::const_buffer, 1> hello_buffer{asio::buffer(*hello_bytes)};
    auto [write_error, written] = co_await connection->write(hello_buffer);
    if (write_error) co_return std::pair{Result::kConnectionFailed, "send Hello to " + endpoint + ": " + write_error.message()};
    counters.bytes_sent.fetch_add(written, std::memory_order_relaxed);

    std::array<std::uint8_t, kReadChunkBytes> buffer;
    for (;;) {
      auto [read_error, n] = co_await connection->read_some(asio::buffer(buffer));
      if (read_error) co_return failure(read_error, "await HelloReply from " + endpoint);
      counters.bytes_received.fetch_add(n, std::memory_order_relaxed);
      if (!splitter.feed(std::span<const std::uint8_t>(buffer.data(), n)).ok()) {
        co_return std::pair{Result::kMalformedMessage, endpoint + ": the server's reply breaks the framing"};
      }
      auto messages = splitter.take_messages();
      for (std::size_t i = 0; i < messages.size(); ++i) {
        const auto& message = messages[i];
        if (message.type == proto::MessageType::kError) {
          vlp::v1::Error error;
          if (!error.ParseFromArray(message.body.data(), static_cast<int>(message.body.size()))) {
            co_return std::pair{Result::kMalformedMessage, endpoint + ": malformed Error instead of HelloReply"};
          }
          co_return std::pair{from_proto(error.code()), endpoint + ": " + error.message()};
        }
        if (message.type != proto::MessageType::kHelloReply) {
          co_return std::pair{Result::kMalformedMessage, endpoint + ": expected HelloReply, got " +
                                                             std::string(proto::to_string(message.type))};
        }
        vlp::v1::HelloReply reply;
        if (!reply.ParseFromArray(message.body.data(), static_cast<int>(message.body.size()))) {
          co_return std::pair{Result::kMalformedMessage, endpoint + ": malformed HelloReply"};
        }
        if (reply.result() != vlp::v1::RESULT_CODE_OK) {
          co_return std::pair{from_proto(reply.result()), endpoint + " refused the session: " + reply.message()};
        }
        apply_limits(reply.limits());
        early_messages.assign(std::make_move_iterator(messages.begin() + static_cast<std::ptrdiff_t>(i) + 1),
                              std::make_move_iterator(messages.end()));
        announce(machine.connected(reply.session_id(), reply.map_version()));
        co_return std::pair{Result::kOk, std::string()};
      }
    }
  }

  void apply_limits(const vlp::v1::Limits& l) {
    // 0 means "not announced": keep the protocol's default.
    limits.max_message_bytes.store(
        l.max_message_bytes() != 0 ? std::min(l.max_message_bytes(), proto::kAbsoluteMaxBodyBytes)
                                   : proto::kDefaultMaxBodyBytes,
        std::memory_order_relaxed);
    limits.max_crop_pixels.store(l.max_crop_pixels(), std::memory_order_relaxed);
    limits.max_crops_per_frame.store(l.max_crops_per_frame(), std::memory_order_relaxed);
  }

  asio::awaitable<void> run_session() {
    last_receive = std::chrono::steady_clock::now();
    for (auto& message : early_messages) dispatch(message);
    early_messages.clear();
    session_running = true;
    co_await (reader() || writer() || pinger());
    session_running = false;
    if (!session_end) session_end.emplace(Result::kConnectionFailed, "session ended");
    close_transport();
  }

  asio::awaitable<void> reader() {
    std::array<std::uint8_t, kReadChunkBytes> buffer;
    while (!session_end) {
      auto [error, n] = co_await connection->read_some(asio::buffer(buffer));
      if (error) {
        if (transport::is_end_of_stream(error)) {
          end_session(Result::kConnectionFailed, "the server closed the connection");
        } else {
          auto [result, message] = failure(error, "read");
          end_session(result, std::move(message));
        }
        co_return;
      }
      counters.bytes_received.fetch_add(n, std::memory_order_relaxed);
      last_receive = std::chrono::steady_clock::now();
      if (!splitter.feed(std::span<const std::uint8_t>(buffer.data(), n)).ok()) {
        end_session(Result::kMalformedMessage,
                    std::string("the server's stream broke framing: ") + proto::to_string(splitter.error()));
        co_return;
      }
      for (auto& message : splitter.take_messages()) dispatch(message);
    }
  }

  template <typename Message>
  bool parse(const proto::FrameSplitter::Message& raw, Message& out) {
    if (out.ParseFromArray(raw.body.data(), static_cast<int>(raw.body.size()))) return true;
    counters.errors_received.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  void dispatch(const proto::FrameSplitter::Message& raw) {
    switch (raw.type) {
      case proto::MessageType::kPosition: {
        vlp::v1::Position message;
        if (!parse(raw, message)) return;
        answered(message.frame_id());
        if (callbacks.on_position) callbacks.on_position(from_proto(message));
        return;
      }
      case proto::MessageType::kNoFix: {
        vlp::v1::NoFix message;
        if (!parse(raw, message)) return;
        answered(message.frame_id());
        if (callbacks.on_no_fix) callbacks.on_no_fix(from_proto(message));
        return;
      }
      case proto::MessageType::kError: {
        vlp::v1::Error message;
        if (!parse(raw, message)) return;
        if (message.frame_id() != 0) answered(message.frame_id());  // refused or dropped: it will not be answered
        counters.errors_received.fetch_add(1, std::memory_order_relaxed);
        if (message.code() == vlp::v1::RESULT_CODE_FRAME_DROPPED) {
          counters.frames_dropped_server.fetch_add(1, std::memory_order_relaxed);
        }
        if (message.fatal()) end_session(from_proto(message.code()), "the server closed the session: " + message.message());
        return;
      }
      case proto::MessageType::kPong: {
        vlp::v1::Pong message;
        if (!parse(raw, message)) return;
        const std::int64_t t3 = clock();
        std::lock_guard lock(clock_mutex);
        clock_offset.add(message.client_send_ns(), message.server_receive_ns(), message.server_send_ns(), t3);
        return;
      }
      case proto::MessageType::kPing: {
        vlp::v1::Ping ping;
        if (!parse(raw, ping) || control.size() >= kMaxQueuedControlMessages) return;
        vlp::v1::Pong pong;
        pong.set_nonce(ping.nonce());
        pong.set_client_send_ns(ping.client_send_ns());
        pong.set_server_receive_ns(clock());
        pong.set_server_send_ns(clock());
        if (auto bytes = proto::encode_message(proto::MessageType::kPong, pong, proto::kDefaultMaxBodyBytes); bytes.ok()) {
          control.push_back(std::move(*bytes));
          writer_signal.cancel();
        }
        return;
      }
      default:
        // Nothing else is meant for a robot; a newer server's extras are ignored.
        return;
    }
  }

  void answered(std::uint64_t frame_id) {
    // Answers come in frame order, so the frame is at (or near) the front.
    for (auto it = unanswered_frames.begin(); it != unanswered_frames.end(); ++it) {
      if (it->frame_id == frame_id) {
        unanswered_frames.erase(it);
        return;
      }
    }
  }

  // What a write carried stays at hand for the next session (see above).
  void remember_written(std::vector<OutgoingMessage>& sent) {
    if (!resend_after_reconnect) return;
    for (OutgoingMessage& message : sent) {
      if (message.lane == OutboxLane::kFrames) {
        unanswered_frames.push_back(std::move(message));
        if (unanswered_frames.size() > kMaxResentFrames) unanswered_frames.pop_front();
      } else {
        recent_samples.push_back(std::move(message));
      }
    }
    if (recent_samples.empty()) return;
    const std::int64_t oldest_needed =
        unanswered_frames.empty() ? recent_samples.back().t_ns
                                  : std::min(unanswered_frames.front().t_ns, recent_samples.back().t_ns);
    while (!recent_samples.empty() && (recent_samples.size() > kMaxResentSamples ||
                                       recent_samples.front().t_ns < oldest_needed - kResentSampleSpanNs)) {
      recent_samples.pop_front();
    }
  }

  // Writes again what the previous session left unanswered: the recent
  // samples first (older than anything in the outbox), then the frames.
  // The samples go even when every frame was answered: some of them may
  // not have reached the server, and the next frame's yaw is bracketed by
  // them (the server skips those it has).
  asio::awaitable<bool> resend_unanswered() {
    if (unanswered_frames.empty() && recent_samples.empty()) co_return true;
    std::vector<asio::const_buffer> buffers;
    for (const OutgoingMessage& m : recent_samples) buffers.emplace_back(asio::buffer(m.bytes));
    for (const OutgoingMessage& m : unanswered_frames) buffers.emplace_back(asio::buffer(m.bytes));
    auto [error, written] = co_await connection->write(buffers);
    if (error) {
      end_session(Result::kConnectionFailed, "write: " + error.message());
      co_return false;
    }
    counters.bytes_sent.fetch_add(written, std::memory_order_relaxed);
    counters.frames_resent.fetch_add(unanswered_frames.size(), std::memory_order_relaxed);
    co_return true;
  }

  // Writes everything that is due in one gather write: pings and pongs at
  // once; frames at once; samples with the next frame, or once the oldest
  // has waited sample_hold (see ClientConfig), or at once when a sent frame
  // still waits for them: the first sample stamped after the lowest crop
  // row of a frame was exposed is what lets the server interpolate yaw at
  // every light of it, and holding that sample for the next frame would
  // delay the frame's answer by a frame period. A frame leaves a readout
  // after its exposure, so that sample usually goes in the frame's own write.
  asio::awaitable<void> writer() {
    // One write carries at most this many messages; the rest go in the next.
    constexpr std::size_t kMaxMessagesPerWrite = 64;
    std::vector<WireBytes> batch;
    std::vector<OutgoingMessage> sent;
    std::vector<asio::const_buffer> buffers;
    // When the lights of the sent frames were exposed, while no sample
    // stamped after that has been sent.
    std::optional<std::int64_t> frame_awaits_sample_after_ns;
    if (!co_await resend_unanswered()) co_return;
    while (!session_end) {
      batch.clear();
      sent.clear();
      if (ping_due) {
        ping_due = false;
        vlp::v1::Ping ping;
        ping.set_nonce(++ping_nonce);
        ping.set_client_send_ns(clock());  // stamped as late as possible: just before the write
        auto encoded = proto::encode_message(proto::MessageType::kPing, ping, proto::kDefaultMaxBodyBytes);
        if (encoded.ok()) batch.push_back(std::move(*encoded));
      }
      while (!control.empty() && batch.size() < kMaxMessagesPerWrite) {
        batch.push_back(std::move(control.front()));
        control.pop_front();
      }
      const OutboxState state = outbox.state();
      const auto hold_until = state.oldest_sample_queued_at + sample_hold;
      const bool frame_awaits = frame_awaits_sample_after_ns && state.newest_sample_t_ns >= *frame_awaits_sample_after_ns;
      const bool samples_due = state.samples > 0 && (state.frames > 0 || frame_awaits || flush_before_end ||
                                                     std::chrono::steady_clock::now() >= hold_until);
      if (state.frames > 0 || samples_due) {
        while (batch.size() + sent.size() < kMaxMessagesPerWrite) {
          std::optional<OutgoingMessage> message = outbox.pop();
          if (!message) break;
          sent.push_back(std::move(*message));
        }
      }
      if (batch.empty() && sent.empty()) {
        if (flush_before_end) {  // everything written: the stop can close the session
          end_session(Result::kOk, "stopped");
          co_return;
        }
        // Nothing due: sleep until the held samples are, or until woken.
        writer_signal.expires_at(state.samples > 0 ? hold_until : asio::steady_timer::time_point::max());
        co_await writer_signal.async_wait(kUseTuple);
        continue;
      }
      buffers.clear();
      for (const WireBytes& bytes : batch) buffers.emplace_back(asio::buffer(bytes));
      for (const OutgoingMessage& message : sent) buffers.emplace_back(asio::buffer(message.bytes));
      auto [error, written] = co_await connection->write(buffers);
      if (error) {
        // Part of it may have reached the server, part not: all of it is
        // written again after the reconnect (the server skips what it has).
        remember_written(sent);
        end_session(Result::kConnectionFailed, "write: " + error.message());
        co_return;
      }
      counters.bytes_sent.fetch_add(written, std::memory_order_relaxed);
      std::optional<std::int64_t> newest_sample_ns;
      for (const OutgoingMessage& message : sent) {
        count_sent(message);
        if (message.lane == OutboxLane::kFrames) {
          frame_awaits_sample_after_ns =
              std::max(frame_awaits_sample_after_ns.value_or(message.lights_exposed_by_ns), message.lights_exposed_by_ns);
        } else {
          newest_sample_ns = std::max(newest_sample_ns.value_or(message.t_ns), message.t_ns);
        }
      }
      // A write's samples go ahead of its frames: one stamped after the
      // frames' lights is already on its way.
      if (frame_awaits_sample_after_ns && newest_sample_ns && *newest_sample_ns >= *frame_awaits_sample_after_ns) {
        frame_awaits_sample_after_ns.reset();
      }
      remember_written(sent);
    }
  }

  void count_sent(const OutgoingMessage& message) {
    switch (message.type) {
      case proto::MessageType::kFrame:
        counters.frames_sent.fetch_add(1, std::memory_order_relaxed);
        counters.crops_sent.fetch_add(message.crops, std::memory_order_relaxed);
        return;
      case proto::MessageType::kYaw: counters.yaw_sent.fetch_add(1, std::memory_order_relaxed); return;
      case proto::MessageType::kOdometry: counters.odometry_sent.fetch_add(1, std::memory_order_relaxed); return;
      case proto::MessageType::kSlamPose: counters.slam_poses_sent.fetch_add(1, std::memory_order_relaxed); return;
      default: return;
    }
  }

  asio::awaitable<void> pinger() {
    asio::steady_timer timer(io);
    while (!session_end) {
      if (std::chrono::steady_clock::now() - last_receive > receive_timeout) {
        end_session(Result::kTimeout,
                    "nothing received from the server for " + std::to_string(receive_timeout.count()) + " ms");
        co_return;
      }
      ping_due = true;
      writer_signal.cancel();
      timer.expires_after(std::min(ping_interval, receive_timeout));
      auto [error] = co_await timer.async_wait(kUseTuple);
      if (error) co_return;  // cancelled: the session is ending
    }
  }

  void shutdown() {
    stopping = true;
    resolver.cancel();
    deadline.cancel();
    backoff_timer.cancel();
    if (session_running && outbox.state().samples > 0) {
      // Samples held for a frame that will not come are written before the
      // session closes (the writer ends it), within a bound for a server
      // that stopped reading.
      constexpr std::chrono::milliseconds kStopFlushTimeout{500};
      flush_before_end = true;
      writer_signal.cancel();
      stop_flush_timer.expires_after(kStopFlushTimeout);
      stop_flush_timer.async_wait([this](boost::system::error_code ec) {
        if (!ec) end_session(Result::kOk, "stopped");
      });
      return;
    }
    end_session(Result::kOk, "stopped");
  }
};

NetworkLink::NetworkLink(const ClientConfig& config, std::shared_ptr<transport::TlsContext> tls, Outbox& outbox,
                         ServerLimits& limits, LinkCounters& counters, LinkCallbacks callbacks)
    : impl_(std::make_unique<Impl>(config, std::move(tls), outbox, limits, counters, std::move(callbacks))) {}

NetworkLink::~NetworkLink() { stop(); }

void NetworkLink::start() {
  if (impl_->thread.joinable()) return;
  Impl* impl = impl_.get();
  asio::co_spawn(impl->io, impl->main_loop(), [impl](std::exception_ptr error) {
    // Only a bug (e.g. bad_alloc) gets here: say so rather than vanish.
    if (error && impl->callbacks.on_status) {
      ConnectionStatus status = impl->machine.status();
      status.state = ConnectionState::kStopped;
      status.last_error = Result::kInternal;
      status.message = "the network thread failed";
      impl->callbacks.on_status(status);
    }
  });
  impl->thread = std::thread([impl] { impl->io.run(); });
}

void NetworkLink::stop() {
  if (!impl_->thread.joinable()) return;
  Impl* impl = impl_.get();
  asio::post(impl->io, [impl] { impl->shutdown(); });
  if (impl->thread.get_id() == std::this_thread::get_id()) return;  // stop() from a callback: the thread ends on its own
  impl->thread.join();
}

void NetworkLink::wake_writer() {
  Impl* impl = impl_.get();
  asio::post(impl->io, [impl] { impl->writer_signal.cancel(); });
}

std::optional<ClockOffsetSample> NetworkLink::clock_offset() const {
  std::lock_guard lock(impl_->clock_mutex);
  return impl_->clock_offset.estimate();
}

}  // namespace vlp::sdk::internal
