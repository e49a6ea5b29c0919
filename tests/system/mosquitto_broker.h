#pragma once
// A real mosquitto broker on 127.0.0.1 for the MQTT system tests, and its
// mosquitto_sub client as the subscriber: Debian's mosquitto and
// mosquitto-clients (deploy/install-deps.sh installs both). A test that
// cannot find them fails saying so; it does not skip.

#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace vlp::testing {

// `name` on PATH, or in the sbin folders where Debian puts mosquitto.
inline std::optional<std::filesystem::path> find_program(const std::string& name) {
  std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  path += ":/usr/sbin:/usr/local/sbin:/sbin";
  std::stringstream folders(path);
  for (std::string folder; std::getline(folders, folder, ':');) {
    if (folder.empty()) continue;
    const std::filesystem::path candidate = std::filesystem::path(folder) / name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

inline std::string missing_mosquitto_message(const std::string& program) {
  return program + " is not installed: the MQTT tests need a real broker and its clients (Debian packages "
                   "mosquitto and mosquitto-clients; deploy/install-deps.sh installs them)";
}

// A loopback port nobody listens on now (bound to 0 and closed again).
inline std::uint16_t free_loopback_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof address;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    if (fd >= 0) ::close(fd);
    return 0;
  }
  ::close(fd);
  return ntohs(address.sin_port);
}

inline bool accepts_connections(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = htons(port);
  const bool ok = fd >= 0 && ::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
  if (fd >= 0) ::close(fd);
  return ok;
}

// mosquitto -c <dir>/mosquitto.conf, listening on 127.0.0.1:port only; its
// log in <dir>/mosquitto.log. `settings` are the config's other lines.
class MosquittoBroker {
 public:
  MosquittoBroker(const std::filesystem::path& binary, const std::filesystem::path& dir, std::uint16_t port,
                  const std::string& settings = "allow_anonymous true\n")
      : port_(port) {
    const std::filesystem::path conf = dir / "mosquitto.conf";
    {
      std::ofstream out(conf);
      out << "listener " << port << " 127.0.0.1\n" << settings << "persistence false\nlog_dest stdout\n";
      // As root, mosquitto would change to its own user, which may not
      // exist where it was not installed as a package.
      if (::geteuid() == 0) out << "user root\n";
    }
    const std::string log = (dir / "mosquitto.log").string();
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
      ::execl(binary.c_str(), binary.c_str(), "-c", conf.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~MosquittoBroker() { kill(); }
  MosquittoBroker(const MosquittoBroker&) = delete;
  MosquittoBroker& operator=(const MosquittoBroker&) = delete;

  // Whether it listens within `timeout`.
  bool wait_listening(std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (accepts_connections(port_)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  // kill -9: a broker that dies, not one that says goodbye.
  void kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  std::uint16_t port_;
  pid_t pid_ = -1;
};

// mosquitto_sub -t '<topic>' -v -C <count> -W <timeout_s> on a thread of
// its own: the lines ("<topic> <payload>") it printed.
class MosquittoSubscriber {
 public:
  MosquittoSubscriber(const std::filesystem::path& binary, std::uint16_t port, const std::string& topic, int count,
                      int timeout_s) {
    const std::string command = binary.string() + " -h 127.0.0.1 -p " + std::to_string(port) + " -t '" + topic +
                                "' -v -C " + std::to_string(count) + " -W " + std::to_string(timeout_s);
    thread_ = std::thread([this, command] {
      FILE* out = ::popen(command.c_str(), "r");
      if (!out) return;
      char* line = nullptr;
      std::size_t capacity = 0;
      for (ssize_t n; (n = ::getline(&line, &capacity, out)) > 0;) {
        std::string text(line, static_cast<std::size_t>(n));
        while (!text.empty() && text.back() == '\n') text.pop_back();
        std::lock_guard lock(mutex_);
        lines_.push_back(std::move(text));
      }
      std::free(line);
      ::pclose(out);
      std::lock_guard lock(mutex_);
      done_ = true;
    });
  }
  ~MosquittoSubscriber() {
    if (thread_.joinable()) thread_.join();
  }
  MosquittoSubscriber(const MosquittoSubscriber&) = delete;
  MosquittoSubscriber& operator=(const MosquittoSubscriber&) = delete;

  // It exited: its count reached, or its timeout.
  bool done() const {
    std::lock_guard lock(mutex_);
    return done_;
  }
  std::vector<std::string> lines() const {
    std::lock_guard lock(mutex_);
    return lines_;
  }
  std::vector<std::string> wait() {
    if (thread_.joinable()) thread_.join();
    return lines();
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> lines_;  // guarded by mutex_
  bool done_ = false;               // guarded by mutex_
  std::thread thread_;
};

}  // namespace vlp::testing
