// vlp-attack-bench: a good robot's round trip while unauthenticated clients
// attack the server (issue 13's target: p99 under 20 ms with 200 of them).
//
//   vlp-attack-bench --server build/server/vlp-server [--attackers 200] [--seconds 20]
//   vlp-attack-bench --certificates DIR ...   (over TLS, as deployed; DIR from
//                                             scripts/make-test-certificates.sh)
//
// Spawns vlp-server on a temporary database (port 0), makes an admin and a
// robot credential with its bootstrap token, uploads a map, and connects
// one robot that sends a Yaw and a Ping every --ping-ms. First
// --baseline-seconds without attackers, then --seconds with --attackers
// clients split evenly over four kinds, each reconnecting whenever the
// server closes it:
//
//   trickle    a Hello header promising 60000 bytes, then a byte every 200 ms
//   ping       a Ping every 100 ms and never a Hello
//   token      AdminRequests with a wrong credential (a vlp1 credential of an
//              unknown key id, so each is looked up in the store), one
//              every 50 ms
//   oversize   an AdminRequest header promising 4 MiB, then bytes as fast
//              as the socket takes them
//
// Over TLS (--certificates) every connection completes a TLS 1.3 handshake
// first (the robot's, the admin calls' and each attacker's, verifying the
// server against DIR/ca.pem), and two more kinds attack the handshake
// itself, which costs the server a key exchange and a signature:
//
//   handshake  full TLS handshakes, each connection closed at once, back
//              to back from --handshake-threads threads
//   hello      a TLS ClientHello never sent: connect, then a byte of
//              garbage every 200 ms (the handshake deadline closes it)
//
// Prints the robot's Ping round trip (p50, p99, max) in both phases, the
// server's RSS before and after the attack (and its peak), its CPU time,
// and how often each kind of attacker was closed. Not a CI test: a
// benchmark (docs/benchmarks.md).
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <csignal>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <openssl/err.h>
#include <openssl/ssl.h>

#include "proto/conversions.h"
#include "proto/framing.h"
#include "sim/scenario.h"
#include "tools/loadgen/server_process.h"
#include "vlp/v1/admin.pb.h"
#include "vlp/v1/robot.pb.h"

namespace {

using Clock = std::chrono::steady_clock;
using vlp::proto::MessageType;
namespace v1 = vlp::v1;

constexpr const char* kBootstrapToken = "attack-bench-bootstrap-admin";
// The form of a credential, of a key id the store does not have.
constexpr const char* kWrongCredential = "vlp1.0123456789abcdef.AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA";

// The client side of TLS (null: plain TCP): the test CA to verify against.
SSL_CTX* g_tls = nullptr;

SSL_CTX* make_client_tls(const std::string& ca_file) {
  SSL_CTX* ctx = SSL_CTX_new(TLS_client_method());
  if (ctx == nullptr) return nullptr;
  SSL_CTX_set_min_proto_version(ctx, TLS1_3_VERSION);
  SSL_CTX_set_verify(ctx, SSL_VERIFY_PEER, nullptr);
  // Retrying a partial write with a buffer elsewhere is fine (the
  // oversize attacker's writes are all zeros).
  SSL_CTX_set_mode(ctx, SSL_MODE_ENABLE_PARTIAL_WRITE | SSL_MODE_ACCEPT_MOVING_WRITE_BUFFER);
  if (SSL_CTX_load_verify_locations(ctx, ca_file.c_str(), nullptr) != 1) {
    SSL_CTX_free(ctx);
    return nullptr;
  }
  return ctx;
}

// One connection: a socket, and its TLS session when the bench runs over TLS.
struct Conn {
  int fd = -1;
  SSL* ssl = nullptr;
  bool ok() const { return fd >= 0; }
};

void close_conn(Conn& c) {
  if (c.ssl != nullptr) SSL_free(c.ssl);
  if (c.fd >= 0) ::close(c.fd);
  c = Conn{};
}

int connect_socket(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return fd;
}

// SNI "localhost" (SSL_set_tlsext_host_name is a macro with a C cast).
long set_server_name(SSL* ssl) {
  static char name[] = "localhost";
  return SSL_ctrl(ssl, SSL_CTRL_SET_TLSEXT_HOSTNAME, TLSEXT_NAMETYPE_host_name, name);
}

// A connection, over TLS with a finished (blocking) handshake when g_tls is set.
Conn connect_to(std::uint16_t port) {
  Conn c;
  c.fd = connect_socket(port);
  if (c.fd < 0 || g_tls == nullptr) return c;
  c.ssl = SSL_new(g_tls);
  if (c.ssl == nullptr || SSL_set_fd(c.ssl, c.fd) != 1 || set_server_name(c.ssl) != 1 ||
      SSL_set1_host(c.ssl, "localhost") != 1 || SSL_connect(c.ssl) != 1) {
    ERR_clear_error();
    close_conn(c);
  }
  return c;
}

// send(2) or SSL_write: bytes taken, 0 when the socket takes none now, -1 on error.
ssize_t send_some(const Conn& c, const void* data, std::size_t n) {
  if (c.ssl == nullptr) {
    const ssize_t k = ::send(c.fd, data, n, MSG_NOSIGNAL);
    return k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) ? 0 : k;
  }
  const int k = SSL_write(c.ssl, data, static_cast<int>(n));
  if (k > 0) return k;
  const int e = SSL_get_error(c.ssl, k);
  ERR_clear_error();
  return e == SSL_ERROR_WANT_WRITE || e == SSL_ERROR_WANT_READ ? 0 : -1;
}

// recv(2) or SSL_read: bytes read, 0 at the peer's close, -1 on error, -2 when nothing is there yet.
ssize_t recv_some(const Conn& c, void* out, std::size_t n) {
  if (c.ssl == nullptr) {
    const ssize_t k = ::recv(c.fd, out, n, 0);
    return k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) ? -2 : k;
  }
  const int k = SSL_read(c.ssl, out, static_cast<int>(n));
  if (k > 0) return k;
  const int e = SSL_get_error(c.ssl, k);
  ERR_clear_error();
  if (e == SSL_ERROR_WANT_READ || e == SSL_ERROR_WANT_WRITE) return -2;
  return e == SSL_ERROR_ZERO_RETURN ? 0 : -1;
}

std::vector<std::uint8_t> frame(MessageType type, const google::protobuf::MessageLite& message) {
  return vlp::proto::encode_frame(type, message.SerializeAsString());
}

std::vector<std::uint8_t> header_only(MessageType type, std::uint32_t body_bytes) {
  return {vlp::proto::kMagic0, vlp::proto::kMagic1, vlp::proto::kProtocolVersion, static_cast<std::uint8_t>(type),
          static_cast<std::uint8_t>(body_bytes >> 24), static_cast<std::uint8_t>(body_bytes >> 16),
          static_cast<std::uint8_t>(body_bytes >> 8), static_cast<std::uint8_t>(body_bytes)};
}

bool send_all(const Conn& c, const std::vector<std::uint8_t>& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = send_some(c, bytes.data() + sent, bytes.size() - sent);
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

// Blocking read of one message within `timeout`; false on close or timeout.
bool read_message(const Conn& c, MessageType& type, std::string& body, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  const auto read_exact = [&](std::uint8_t* out, std::size_t n) {
    std::size_t got = 0;
    while (got < n) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0) return false;
      // TLS may hold decrypted bytes already read off the socket.
      if (c.ssl == nullptr || SSL_pending(c.ssl) == 0) {
        pollfd p{c.fd, POLLIN, 0};
        if (::poll(&p, 1, static_cast<int>(left)) <= 0) return false;
      }
      const ssize_t k = recv_some(c, out + got, n - got);
      if (k == -2) continue;  // a TLS record not yet whole
      if (k <= 0) return false;
      got += static_cast<std::size_t>(k);
    }
    return true;
  };
  std::array<std::uint8_t, vlp::proto::kHeaderBytes> header{};
  if (!read_exact(header.data(), header.size())) return false;
  const vlp::proto::HeaderResult parsed = vlp::proto::parse_header(header, vlp::proto::kAbsoluteMaxBodyBytes);
  if (!parsed.ok) return false;
  type = parsed.header.type;
  body.resize(parsed.header.body_bytes);
  return read_exact(reinterpret_cast<std::uint8_t*>(body.data()), body.size());
}

// One admin request on its own connection; the reply if it came and is OK.
std::optional<v1::AdminReply> admin_call(std::uint16_t port, v1::AdminRequest request, const std::string& token) {
  Conn c = connect_to(port);
  if (!c.ok()) return std::nullopt;
  request.set_request_id(1);
  request.set_credentials(token);
  MessageType type{};
  std::string body;
  v1::AdminReply reply;
  const bool ok = send_all(c, frame(MessageType::kAdminRequest, request)) &&
                  read_message(c, type, body, std::chrono::seconds(10)) && type == MessageType::kAdminReply &&
                  reply.ParseFromString(body);
  close_conn(c);
  if (!ok) return std::nullopt;
  if (reply.result() != v1::RESULT_CODE_OK) {
    std::fprintf(stderr, "vlp-attack-bench: refused: %s\n", reply.message().c_str());
    return std::nullopt;
  }
  return reply;
}

// A credential made with the bootstrap token; "" if refused.
std::string make_credential(std::uint16_t port, const std::string& role, const std::string& building,
                            const std::string& name) {
  v1::AdminRequest request;
  request.mutable_credential_make()->set_role(role);
  request.mutable_credential_make()->set_building(building);
  request.mutable_credential_make()->set_name(name);
  const std::optional<v1::AdminReply> reply = admin_call(port, std::move(request), kBootstrapToken);
  return reply ? reply->credential_made().token() : std::string();
}

struct Percentiles {
  double p50_ms = 0, p99_ms = 0, max_ms = 0;
  std::size_t count = 0;
};

Percentiles percentiles(std::vector<double> ms) {
  Percentiles p;
  p.count = ms.size();
  if (ms.empty()) return p;
  std::sort(ms.begin(), ms.end());
  const auto at = [&](double q) { return ms[std::min(ms.size() - 1, static_cast<std::size_t>(q * static_cast<double>(ms.size())))]; };
  p.p50_ms = at(0.50);
  p.p99_ms = at(0.99);
  p.max_ms = ms.back();
  return p;
}

enum class Kind { kTrickle, kPing, kToken, kOversize, kHello };
constexpr std::size_t kKinds = 5;
constexpr std::array<const char*, kKinds> kKindNames = {"trickle", "ping", "token", "oversize", "hello"};

struct Attacker {
  Kind kind = Kind::kTrickle;
  Conn conn;
  Clock::time_point next;
  std::uint64_t sent = 0;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vlp-attack-bench: a good robot's round trip while unauthenticated clients attack vlp-server"};
  std::string server_binary = "build/server/vlp-server";
  int attackers = 200;
  double seconds = 20.0;
  double baseline_seconds = 5.0;
  int ping_ms = 20;
  app.add_option("--server", server_binary, "the vlp-server binary to spawn");
  app.add_option("--attackers", attackers, "attacking connections, split over trickle, ping, token, oversize");
  app.add_option("--seconds", seconds, "length of the attack");
  app.add_option("--baseline-seconds", baseline_seconds, "pings before the attack");
  app.add_option("--ping-ms", ping_ms, "the robot's Ping interval")->check(CLI::Range(1, 10'000));
  std::string certificates;
  int handshake_threads = 2;
  app.add_option("--certificates", certificates,
                 "over TLS: a folder made by scripts/make-test-certificates.sh (server.pem, server.key, ca.pem)");
  app.add_option("--handshake-threads", handshake_threads, "over TLS: threads making back-to-back handshakes")
      ->check(CLI::Range(0, 16));
  CLI11_PARSE(app, argc, argv);
  if (attackers < 0 || attackers > 2000 || seconds <= 0 || seconds > 3600 || baseline_seconds < 0 ||
      baseline_seconds > 600) {
    std::fprintf(stderr, "vlp-attack-bench: --attackers 0..2000, --seconds (0, 3600], --baseline-seconds 0..600\n");
    return 2;
  }
  const bool tls = !certificates.empty();
  // SSL_write writes with write(2): a peer's close must be an error, not SIGPIPE.
  std::signal(SIGPIPE, SIG_IGN);
  std::vector<std::string> server_args = {"--transport", "plain"};
  if (tls) {
    SSL_load_error_strings();
    g_tls = make_client_tls(certificates + "/ca.pem");
    if (g_tls == nullptr) {
      std::fprintf(stderr, "vlp-attack-bench: cannot read %s/ca.pem\n", certificates.c_str());
      return 2;
    }
    server_args = {"--tls-certificate-file", certificates + "/server.pem", "--tls-private-key-file",
                   certificates + "/server.key"};
  } else {
    handshake_threads = 0;
  }

  // Plain TCP unless --certificates: then everything goes over TLS 1.3.
  auto spawned = vlp::loadgen::SpawnedServer::start(server_binary, kBootstrapToken, 4000, 0, server_args);
  if (!spawned) {
    std::fprintf(stderr, "vlp-attack-bench: %s\n", spawned.error().message.c_str());
    return 1;
  }
  const std::uint16_t port = spawned->port();

  // A map for the robot's building.
  vlp::sim::ScenarioOptions options;
  options.size = 2;
  auto scenario = vlp::sim::make_scenario("moving", options);
  if (!scenario) {
    std::fprintf(stderr, "vlp-attack-bench: %s\n", scenario.error().message.c_str());
    return 1;
  }
  // Credentials as an operator makes them, then the map.
  const std::string admin_credential = make_credential(port, "server-admin", "", "bench-admin");
  const std::string robot_credential = make_credential(port, "robot", scenario->building, "bench-robot");
  if (admin_credential.empty() || robot_credential.empty()) {
    std::fprintf(stderr, "vlp-attack-bench: the credentials could not be made\n");
    return 1;
  }
  {
    v1::AdminRequest put;
    vlp::LedMap map = scenario->map;
    map.building = scenario->building;
    *put.mutable_map_put()->mutable_map() = vlp::proto::ToProto(map);
    if (!admin_call(port, std::move(put), admin_credential)) {
      std::fprintf(stderr, "vlp-attack-bench: map upload failed\n");
      return 1;
    }
  }

  // The good robot.
  Conn robot = connect_to(port);
  v1::Hello hello;
  hello.set_protocol_version(1);
  hello.set_robot_id("good-robot");
  hello.set_building(scenario->building);
  hello.set_credentials(robot_credential);
  *hello.mutable_camera() = vlp::proto::ToProto(scenario->camera);
  *hello.mutable_mount() = vlp::proto::ToProto(scenario->mount);
  {
    MessageType type{};
    std::string body;
    v1::HelloReply reply;
    if (!robot.ok() || !send_all(robot, frame(MessageType::kHello, hello)) ||
        !read_message(robot, type, body, std::chrono::seconds(10)) || type != MessageType::kHelloReply ||
        !reply.ParseFromString(body) || reply.result() != v1::RESULT_CODE_OK) {
      std::fprintf(stderr, "vlp-attack-bench: the robot's Hello was not accepted\n");
      return 1;
    }
  }
  std::atomic<bool> attacking{false};
  std::atomic<bool> done{false};
  std::vector<double> baseline_ms, attack_ms;
  std::uint64_t lost_pongs = 0;
  std::thread robot_thread([&] {
    std::uint64_t nonce = 0;
    std::int64_t t_ns = 1'000'000'000;
    while (!done) {
      v1::Yaw yaw;
      yaw.set_t_ns(t_ns += 20'000'000);
      yaw.set_yaw_rad(0.1);
      v1::Ping ping;
      ping.set_nonce(++nonce);
      const auto sent = Clock::now();
      std::vector<std::uint8_t> bytes = frame(MessageType::kYaw, yaw);
      const auto p = frame(MessageType::kPing, ping);
      bytes.insert(bytes.end(), p.begin(), p.end());
      if (!send_all(robot, bytes)) break;
      MessageType type{};
      std::string body;
      bool answered = false;
      while (read_message(robot, type, body, std::chrono::seconds(2))) {
        v1::Pong pong;
        if (type == MessageType::kPong && pong.ParseFromString(body) && pong.nonce() == nonce) {
          answered = true;
          break;
        }
      }
      if (!answered) {
        ++lost_pongs;
        continue;
      }
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
      (attacking ? attack_ms : baseline_ms).push_back(ms);
      std::this_thread::sleep_for(std::chrono::milliseconds(ping_ms));
    }
  });

  std::this_thread::sleep_for(std::chrono::duration<double>(baseline_seconds));
  const auto before = vlp::loadgen::sample_process(spawned->pid());

  // The attack.
  std::vector<Attacker> crowd(static_cast<std::size_t>(attackers));
  // The ClientHello-less kind only means something over TLS.
  const std::size_t kinds = tls ? kKinds : kKinds - 1;
  for (std::size_t i = 0; i < crowd.size(); ++i) crowd[i].kind = static_cast<Kind>(i % kinds);
  std::array<std::uint64_t, kKinds> closed{};
  std::array<std::uint64_t, kKinds> connects{};
  const std::vector<std::uint8_t> zeros(64 * 1024, 0);
  v1::AdminRequest wrong;
  wrong.set_credentials(kWrongCredential);
  wrong.mutable_map_list();
  const auto wrong_bytes = frame(MessageType::kAdminRequest, wrong);
  v1::Ping attacker_ping;
  attacker_ping.set_nonce(7);
  const auto ping_bytes = frame(MessageType::kPing, attacker_ping);
  attacking = true;
  std::atomic<std::uint64_t> handshakes{0}, handshakes_failed{0};
  std::vector<std::thread> handshakers;
  const auto attack_end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  for (int i = 0; i < handshake_threads; ++i) {
    handshakers.emplace_back([&] {
      while (Clock::now() < attack_end) {
        Conn c = connect_to(port);
        (c.ok() ? handshakes : handshakes_failed).fetch_add(1);
        if (!c.ok()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
        close_conn(c);
      }
    });
  }
  std::vector<pollfd> fds;
  std::vector<char> sink(64 * 1024);
  while (Clock::now() < attack_end) {
    const auto now = Clock::now();
    for (Attacker& a : crowd) {
      if (now < a.next) continue;
      const auto kind = static_cast<std::size_t>(a.kind);
      if (!a.conn.ok()) {
        // The hello kind never starts TLS; the others finish its handshake first.
        if (a.kind == Kind::kHello) {
          a.conn.fd = connect_socket(port);
        } else {
          a.conn = connect_to(port);
        }
        if (!a.conn.ok()) {
          a.next = now + std::chrono::milliseconds(100);
          continue;
        }
        ::fcntl(a.conn.fd, F_SETFL, O_NONBLOCK);
        ++connects[kind];
        a.sent = 0;
        if (a.kind == Kind::kTrickle) send_some(a.conn, header_only(MessageType::kHello, 60000).data(), 8);
        if (a.kind == Kind::kOversize) send_some(a.conn, header_only(MessageType::kAdminRequest, 4u << 20).data(), 8);
      }
      switch (a.kind) {
        case Kind::kTrickle:
          send_some(a.conn, zeros.data(), 1);
          a.next = now + std::chrono::milliseconds(200);
          break;
        case Kind::kPing:
          send_some(a.conn, ping_bytes.data(), ping_bytes.size());
          a.next = now + std::chrono::milliseconds(100);
          break;
        case Kind::kToken:
          send_some(a.conn, wrong_bytes.data(), wrong_bytes.size());
          a.next = now + std::chrono::milliseconds(50);
          break;
        case Kind::kOversize:
          while (a.sent < (4u << 20)) {
            const ssize_t n = send_some(a.conn, zeros.data(), zeros.size());
            if (n <= 0) break;
            a.sent += static_cast<std::uint64_t>(n);
          }
          a.next = now + std::chrono::milliseconds(20);
          break;
        case Kind::kHello:
          ::send(a.conn.fd, "x", 1, MSG_NOSIGNAL);  // never a valid TLS record
          a.next = now + std::chrono::milliseconds(200);
          break;
      }
    }
    // Replies are read and dropped; a close sends the attacker round again.
    fds.clear();
    for (const Attacker& a : crowd) fds.push_back(pollfd{a.conn.fd, POLLIN, 0});
    ::poll(fds.data(), fds.size(), 10);
    for (std::size_t i = 0; i < crowd.size(); ++i) {
      if (!crowd[i].conn.ok() || (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      // recv_some reads the raw socket for the hello kind: it has no TLS session.
      const ssize_t n = recv_some(crowd[i].conn, sink.data(), sink.size());
      if (n == 0 || n == -1) {
        close_conn(crowd[i].conn);
        ++closed[static_cast<std::size_t>(crowd[i].kind)];
        crowd[i].next = Clock::now() + std::chrono::milliseconds(50);
      }
    }
  }
  for (std::thread& t : handshakers) t.join();
  attacking = false;
  const auto after = vlp::loadgen::sample_process(spawned->pid());
  for (Attacker& a : crowd) close_conn(a.conn);
  done = true;
  robot_thread.join();
  close_conn(robot);
  spawned->stop();

  const Percentiles b = percentiles(baseline_ms);
  const Percentiles a = percentiles(attack_ms);
  std::printf("good robot Ping round trip (Yaw + Ping every %d ms)\n", ping_ms);
  std::printf("  baseline        %6zu pings  p50 %6.2f ms  p99 %6.2f ms  max %7.2f ms\n", b.count, b.p50_ms, b.p99_ms,
              b.max_ms);
  std::printf("  under attack    %6zu pings  p50 %6.2f ms  p99 %6.2f ms  max %7.2f ms  (%d attackers, %.0f s)\n",
              a.count, a.p50_ms, a.p99_ms, a.max_ms, attackers, seconds);
  std::printf("  pongs lost      %llu\n", static_cast<unsigned long long>(lost_pongs));
  if (before && after) {
    std::printf("server RSS        before %.1f MiB  after %.1f MiB  peak %.1f MiB; CPU during the attack %.1f s\n",
                static_cast<double>(before->rss_kib) / 1024.0, static_cast<double>(after->rss_kib) / 1024.0,
                static_cast<double>(after->peak_rss_kib) / 1024.0, after->cpu_s - before->cpu_s);
  }
  std::printf("transport         %s\n", tls ? "TLS 1.3" : "plain TCP");
  if (handshake_threads > 0) {
    std::printf("handshake flood   %llu handshakes finished (%.0f/s), %llu failed, from %d threads\n",
                static_cast<unsigned long long>(handshakes.load()), static_cast<double>(handshakes.load()) / seconds,
                static_cast<unsigned long long>(handshakes_failed.load()), handshake_threads);
  }
  std::printf("attackers closed by the server (connections made):");
  for (std::size_t k = 0; k < kinds; ++k) {
    std::printf("  %s %llu (%llu)", kKindNames[k], static_cast<unsigned long long>(closed[k]),
                static_cast<unsigned long long>(connects[k]));
  }
  std::printf("\n");
  return a.p99_ms < 20.0 ? 0 : 3;
}
