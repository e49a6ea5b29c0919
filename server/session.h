#pragma once
// One connection: a robot (Hello first) or an admin tool (AdminRequest
// first), over the transport the server was configured with (TLS 1.3 or
// plain TCP: transport/transport.h; this class is the protocol part, the
// transport the byte stream under it). Three coroutines share the
// connection's strand:
//
//   (first)   the reader finishes the TLS handshake, within the handshake
//             deadline: a client that never completes it is closed when
//             the deadline passes, like one that never says Hello.
//   reader    reads an 8-byte header, checks it (parse_header: magic,
//             version, type, length <= the limit; before a credential is
//             accepted also the HandshakeBudget's 64 KiB and message count)
//             and only then reads the body, parses it (a large one on the
//             worker pool) and acts on it. The handshake makes the session
//             a positioning, survey or admin one: from then on its
//             SessionHandler (session_handler.h) takes the role's messages;
//             sensor data goes to the robot's pipeline on the worker pool,
//             nothing heavy runs here.
//   writer    drains the bounded outgoing queue, several messages per write.
//   watchdog  sleeps until the next read deadline (ReadDeadlines: handshake,
//             one per message from its first byte, idle) or the write
//             timeout, and enforces it by a fatal Error and cancelling the
//             read; reads never move a deadline.
//
// What the session is doing (securing, handshaking, admin, positioning,
// surveying, draining, closing, closed) and what each message read means
// in it is decided by a SessionState (server/session_state.h), values
// without a socket; the coroutines carry its decisions out.
//
// Fatal errors (bad framing, failed handshake, idle timeout, shutdown) are
// sent as an Error (or HelloReply) with fatal = true; the writer flushes it
// and then closes. A client that does not read its answers fills the
// outgoing queue (kMaxOutgoingMessages / kMaxOutgoingBytes) and is closed.
//
// Thread safety: the coroutines and all state run on the strand; deliver(),
// describe(), shut_down() and end_for_revoked_credential() are safe from any
// thread.

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <boost/asio/awaitable.hpp>
#include <boost/asio/cancellation_signal.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>

#include "proto/framing.h"
#include "server/answer_handoff.h"
#include "server/authenticator.h"
#include "server/client_message.h"
#include "server/handshake.h"
#include "server/handshake_budget.h"
#include "server/read_deadlines.h"
#include "server/reply_sink.h"
#include "server/server_context.h"
#include "server/session_handler.h"
#include "server/session_registry.h"
#include "server/session_state.h"
#include "server/wire_answers.h"
#include "transport/transport.h"

namespace vlp::server {

// A session's read buffer starts at kInitialReadBufferBytes, so idle
// connections stay cheap, and grows (once) to hold twice the largest message
// its client has sent, up to kMaxReadBufferBytes: a robot's frame of crops
// and the samples riding with it then come in one read and are parsed in
// place. Larger bodies (map uploads) are read into a buffer of their own.
inline constexpr std::size_t kInitialReadBufferBytes = 8192;
inline constexpr std::size_t kMaxReadBufferBytes = 256 * 1024;
// The kernel's send buffer per connection. Answers are a few hundred bytes
// at the robot's frame rate, so this holds seconds of them; a client that
// stops reading then fills it and the session's own bounded queue (below)
// takes over, instead of the kernel growing the buffer to megabytes per
// connection on its own.
inline constexpr int kSocketSendBufferBytes = 64 * 1024;
// Outgoing messages (and bytes) a session may have queued before its client
// counts as not reading.
inline constexpr std::size_t kMaxOutgoingMessages = 4096;
inline constexpr std::size_t kMaxOutgoingBytes = 16u << 20;
// Messages gathered into one socket write.
inline constexpr std::size_t kMaxWriteBatchMessages = 64;
// Bodies larger than this are parsed on the worker pool, not the I/O
// thread (a 4 MB map takes tens of milliseconds to parse, which every
// other robot would wait out); only after a credential has been accepted,
// since unauthenticated bodies are at most kMaxBodyBytesBeforeHandshake.
inline constexpr std::size_t kMaxBodyBytesParsedOnIoThread = kMaxReadBufferBytes / 2;
// A body larger than the read buffer is read into its own vector, which
// starts at this and doubles as bytes arrive, so that a declared size costs
// memory only once the bytes are there.
inline constexpr std::size_t kFirstLargeBodyBytes = 64 * 1024;
// A write that makes no progress for this long means the peer stopped reading.
inline constexpr std::chrono::seconds kWriteTimeout{10};

class Session : public SessionHandle,
                public ReplySink,
                private SessionLink,
                public std::enable_shared_from_this<Session> {
 public:
  using Executor = boost::asio::strand<boost::asio::io_context::executor_type>;
  using Clock = std::chrono::steady_clock;

  // `transport`'s socket was accepted on `strand` (a strand of the I/O context).
  Session(std::unique_ptr<transport::Transport> transport, Executor strand, ServerContext& context);
  ~Session() override;

  void start();

  bool describe(v1::SessionInfo& out) const override;
  void shut_down() override;
  void end_for_revoked_credential(std::string message) override;
  void deliver(std::vector<std::uint8_t> encoded_frame) override;

 private:
  boost::asio::awaitable<void> read_loop();
  // The TLS handshake (nothing for plain TCP); false: closed.
  boost::asio::awaitable<bool> secure();
  boost::asio::awaitable<void> write_loop();
  boost::asio::awaitable<void> watchdog();
  // Finishes what the shutdown says, then closes with SHUTTING_DOWN.
  boost::asio::awaitable<void> graceful_close(SessionState::Shutdown shutdown);

  boost::asio::awaitable<void> handle(proto::MessageType type, ParsedClientMessage parsed,
                                      Clock::time_point received, std::int64_t received_ns);
  // Before a credential is accepted: every message counts (budget_).
  boost::asio::awaitable<void> handle_before_handshake(proto::MessageType type, MessageAction action,
                                                       ParsedClientMessage& parsed, std::int64_t received_ns);
  boost::asio::awaitable<void> handle_hello(const v1::Hello& hello);
  // The first AdminRequest with an accepted credential makes this an admin session.
  boost::asio::awaitable<void> handle_admin_credential(ClientMessage& message);
  // Refusal if the peer's address may not try a credential now (throttle).
  std::optional<Refusal> credential_locked_out(const char* what);
  // SessionLink, for the handler.
  boost::asio::awaitable<bool> credential_failed(const char* what) override;
  void not_idle() override;
  bool ending() const override { return state_.ending(); }
  bool closed() const override { return state_.closed(); }
  void authenticated();
  void enforce_read_deadline(ReadDeadline expired);
  std::shared_ptr<AnswerSink> answer_sink(AnswerTaps taps = {});
  // The robot's new connection took the pipeline over: close (strand).
  void release_pipeline();
  void handle_ping(const v1::Ping& ping, std::int64_t received_ns);
  void refuse_hello(const Refusal& refusal);

  void send_refusal(const Refusal& refusal) override;
  void enqueue(std::vector<std::uint8_t> encoded) override;
  // Moves what handoff_ holds into outgoing_; false if the session is (now) closed.
  bool adopt_handed_off();
  // Appends to outgoing_, or closes a client that is not reading; false if closed.
  bool push_outgoing(std::vector<std::uint8_t> encoded);
  void close_after(std::vector<std::uint8_t> last) override;
  void stop_reading();
  void close_now();
  void wake_writer();
  std::string tag() const override;  // "[session 12 10.0.0.5:51234 robot r7]" for logs

  ServerContext& context_;
  const std::unique_ptr<transport::Transport> transport_;
  Executor strand_;
  std::uint64_t id_ = 0;
  std::string peer_;
  std::string peer_address_;  // without the port: the throttle's key
  std::int64_t connected_unix_ns_ = 0;

  // Strand only.
  SessionState state_;  // the phase, the pipeline's hold, the write under way
  HandshakeBudget budget_;
  ReadDeadlines deadlines_;
  boost::asio::cancellation_signal read_cancel_;
  boost::asio::steady_timer write_signal_;
  boost::asio::steady_timer watchdog_timer_;
  std::deque<std::vector<std::uint8_t>> outgoing_;
  std::size_t outgoing_bytes_ = 0;

  // Answers from the worker pool: straight to the socket while the writer is
  // idle, else handed to it (server/answer_handoff.h). Any thread.
  AnswerHandoff handoff_;

  // Written once at the handshake (strand), read by describe() from any thread.
  mutable std::mutex info_mutex_;
  std::unique_ptr<SessionHandler> handler_;  // what the credential made the session
  std::string robot_id_;
  std::string building_;
  v1::SyncPolicy sync_policy_ = v1::SYNC_POLICY_UNSPECIFIED;
  v1::SessionMode mode_ = v1::SESSION_MODE_UNSPECIFIED;
  std::string credential_name_;  // empty: the legacy shared robot token
};

}  // namespace vlp::server
