#pragma once
// A robot speaking the raw wire protocol over loopback, for the system tests
// that send what the SDK never would (bad values, a second robot's Hello, a
// stream cut by a kill -9) and read every reply as it comes.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <google/protobuf/message_lite.h>

#include "proto/framing.h"

namespace vlp::testing {

class RawRobot {
 public:
  explicit RawRobot(int port, int read_timeout_ms = 10'000) : read_timeout_ms_(read_timeout_ms) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
      ::close(fd_);
      fd_ = -1;
      return;
    }
    // Small messages go out at once, as the SDK's do: without it Nagle's
    // algorithm holds a write for the peer's delayed ACK (~40 ms).
    const int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  ~RawRobot() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawRobot(const RawRobot&) = delete;
  RawRobot& operator=(const RawRobot&) = delete;

  bool connected() const { return fd_ >= 0; }

  bool send(proto::MessageType type, const google::protobuf::MessageLite& message) {
    const std::vector<std::uint8_t> bytes = proto::encode_frame(type, message.SerializeAsString());
    return fd_ >= 0 && ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(bytes.size());
  }

  struct Received {
    proto::MessageType type;
    std::vector<std::uint8_t> body;
    template <typename Message>
    std::optional<Message> as() const {
      Message m;
      if (!m.ParseFromArray(body.data(), static_cast<int>(body.size()))) return std::nullopt;
      return m;
    }
  };

  // The next message of any type, or nullopt (closed, timed out, bad framing).
  std::optional<Received> next_any() {
    std::uint8_t header[proto::kHeaderBytes];
    if (!read_exact(header, sizeof header)) return std::nullopt;
    const proto::HeaderResult h =
        proto::parse_header(std::span<const std::uint8_t, proto::kHeaderBytes>(header), proto::kAbsoluteMaxBodyBytes);
    if (!h.ok) return std::nullopt;
    Received r{h.header.type, std::vector<std::uint8_t>(h.header.body_bytes)};
    if (!read_exact(r.body.data(), r.body.size())) return std::nullopt;
    return r;
  }

  // The next message of `type` (others are skipped), or nullopt.
  template <typename Message>
  std::optional<Message> next(proto::MessageType type) {
    for (;;) {
      std::optional<Received> r = next_any();
      if (!r) return std::nullopt;
      if (r->type == type) return r->as<Message>();
    }
  }

 private:
  bool read_exact(std::uint8_t* out, std::size_t n) {
    for (std::size_t got = 0; got < n;) {
      pollfd p{fd_, POLLIN, 0};
      if (fd_ < 0 || ::poll(&p, 1, read_timeout_ms_) <= 0) return false;
      const ssize_t k = ::recv(fd_, out + got, n - got, 0);
      if (k <= 0) return false;
      got += static_cast<std::size_t>(k);
    }
    return true;
  }
  int fd_ = -1;
  int read_timeout_ms_;
};

}  // namespace vlp::testing
