#pragma once
// A scripted vlp server for SDK tests, on 127.0.0.1 and a port the kernel
// picks: answers Hello (accept or refuse), each Frame with a Position
// carrying its frame_id, each Ping with a Pong; it can stall (stop reading
// after the handshake, as a server that hangs) and can be stopped and
// restarted on the same port. Plain blocking sockets on its own thread, so
// it shares no code with the SDK's Asio client.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "vlp/v1/common.pb.h"

namespace vlp::sdk::testing {

struct FakeServerOptions {
  vlp::v1::ResultCode hello_result = vlp::v1::RESULT_CODE_OK;
  bool stall_after_hello = false;  // never read again: the client's writes back up
  std::uint16_t port = 0;          // 0: any free port
  bool answer_frames = true;       // false: frames are read and never answered (a server about to die)
};

class FakeServer {
 public:
  explicit FakeServer(FakeServerOptions options = {});
  ~FakeServer();  // stop()

  bool start();  // false if the port cannot be bound
  void stop();   // closes the listener and every connection
  std::uint16_t port() const { return port_; }

  int hellos() const { return hellos_.load(); }
  int frames() const { return frames_.load(); }
  int yaws() const { return yaws_.load(); }
  std::vector<std::uint64_t> frame_ids() const;
  // yaws() as each frame arrived, in frame order.
  std::vector<int> yaws_at_frames() const;

 private:
  void accept_loop();
  void serve(int fd);

  FakeServerOptions options_;
  std::uint16_t port_ = 0;
  int listen_fd_ = -1;
  std::atomic<bool> stopping_{false};
  std::atomic<int> hellos_{0};
  std::atomic<int> frames_{0};
  std::atomic<int> yaws_{0};
  mutable std::mutex mutex_;
  std::vector<std::uint64_t> frame_ids_;
  std::vector<int> yaws_at_frames_;
  std::vector<int> client_fds_;
  std::vector<std::thread> threads_;
  std::thread acceptor_;
};

}  // namespace vlp::sdk::testing
