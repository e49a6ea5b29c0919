#include "tests/sdk/fake_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <string>

#include "proto/framing.h"
#include "vlp/v1/robot.pb.h"

namespace vlp::sdk::testing {

namespace {

bool write_all(int fd, const std::vector<std::uint8_t>& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

template <typename Message>
bool send_message(int fd, proto::MessageType type, const Message& message) {
  return write_all(fd, proto::encode_frame(type, message.SerializeAsString()));
}

}  // namespace

FakeServer::FakeServer(FakeServerOptions options) : options_(options) {}

FakeServer::~FakeServer() { stop(); }

bool FakeServer::start() {
  stopping_ = false;
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
  if (listen_fd_ < 0) return false;
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = htons(options_.port);
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      ::listen(listen_fd_, 16) != 0) {
    ::close(listen_fd_);
    listen_fd_ = -1;
    return false;
  }
  socklen_t length = sizeof address;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&address), &length);
  port_ = ntohs(address.sin_port);
  options_.port = port_;  // a restart binds the same port
  acceptor_ = std::thread([this] { accept_loop(); });
  return true;
}

void FakeServer::stop() {
  stopping_ = true;
  if (acceptor_.joinable()) acceptor_.join();
  {
    std::lock_guard lock(mutex_);
    for (int fd : client_fds_) ::shutdown(fd, SHUT_RDWR);
  }
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
  threads_.clear();
  {
    std::lock_guard lock(mutex_);
    for (int fd : client_fds_) ::close(fd);
    client_fds_.clear();
  }
  if (listen_fd_ >= 0) ::close(listen_fd_);
  listen_fd_ = -1;
}

std::vector<std::uint64_t> FakeServer::frame_ids() const {
  std::lock_guard lock(mutex_);
  return frame_ids_;
}

std::vector<int> FakeServer::yaws_at_frames() const {
  std::lock_guard lock(mutex_);
  return yaws_at_frames_;
}

void FakeServer::accept_loop() {
  while (!stopping_) {
    pollfd p{listen_fd_, POLLIN, 0};
    if (::poll(&p, 1, 20) <= 0) continue;
    const int fd = ::accept(listen_fd_, nullptr, nullptr);
    if (fd < 0) continue;
    std::lock_guard lock(mutex_);
    client_fds_.push_back(fd);
    threads_.emplace_back([this, fd] { serve(fd); });
  }
}

void FakeServer::serve(int fd) {
  proto::FrameSplitter splitter;
  std::array<std::uint8_t, 65536> buffer{};
  bool handshaken = false;
  while (!stopping_) {
    if (handshaken && options_.stall_after_hello) {
      ::usleep(10'000);  // hold the connection open, read nothing
      continue;
    }
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 20) <= 0) continue;
    const ssize_t n = ::recv(fd, buffer.data(), buffer.size(), 0);
    if (n <= 0) return;
    if (!splitter.feed(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n))).ok()) return;
    for (const auto& message : splitter.take_messages()) {
      const auto* body = message.body.data();
      const int size = static_cast<int>(message.body.size());
      switch (message.type) {
        case proto::MessageType::kHello: {
          ++hellos_;
          vlp::v1::HelloReply reply;
          reply.set_result(options_.hello_result);
          reply.set_session_id("fake-" + std::to_string(hellos_.load()));
          reply.set_map_version(7);
          reply.mutable_limits()->set_max_message_bytes(proto::kDefaultMaxBodyBytes);
          if (!send_message(fd, proto::MessageType::kHelloReply, reply)) return;
          if (options_.hello_result != vlp::v1::RESULT_CODE_OK) {
            ::shutdown(fd, SHUT_RDWR);
            return;
          }
          handshaken = true;
          break;
        }
        case proto::MessageType::kFrame: {
          vlp::v1::Frame frame;
          if (!frame.ParseFromArray(body, size)) return;
          ++frames_;
          {
            std::lock_guard lock(mutex_);
            frame_ids_.push_back(frame.frame_id());
            yaws_at_frames_.push_back(yaws_.load());
          }
          if (!options_.answer_frames) break;
          vlp::v1::Position position;
          position.set_frame_id(frame.frame_id());
          position.set_t_ns(frame.t_ns());
          position.set_x_m(1.0 + static_cast<double>(frame.crops_size()));
          position.set_y_m(2.0);
          position.set_source(vlp::v1::POSITION_SOURCE_VLP);
          for (int i = 0; i < 36; ++i) position.add_covariance(i % 7 == 0 ? 0.01 : 0.0);
          position.add_led_ids(3);
          if (!send_message(fd, proto::MessageType::kPosition, position)) return;
          break;
        }
        case proto::MessageType::kYaw: ++yaws_; break;
        case proto::MessageType::kPing: {
          vlp::v1::Ping ping;
          if (!ping.ParseFromArray(body, size)) return;
          vlp::v1::Pong pong;
          pong.set_nonce(ping.nonce());
          pong.set_client_send_ns(ping.client_send_ns());
          // The fake server's clock runs exactly 1 s ahead of the robot's.
          pong.set_server_receive_ns(ping.client_send_ns() + 1'000'000'000);
          pong.set_server_send_ns(ping.client_send_ns() + 1'000'000'000);
          if (!send_message(fd, proto::MessageType::kPong, pong)) return;
          break;
        }
        default: break;
      }
    }
  }
}

}  // namespace vlp::sdk::testing
