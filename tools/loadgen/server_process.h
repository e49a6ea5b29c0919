#pragma once
// The server under load, seen from outside: its CPU time and memory from
// /proc, and (with --spawn-server) the child process itself, started on port
// 0 with a temporary database.
//
// Thread safety: none; used from the load generator's main thread.

#include <sys/types.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/expected.h"

namespace vlp::loadgen {

struct ProcessSample {
  double cpu_s = 0.0;       // utime + stime
  std::uint64_t rss_kib = 0;  // VmRSS
  std::uint64_t peak_rss_kib = 0;  // VmHWM
};

Expected<ProcessSample> sample_process(pid_t pid);

class SpawnedServer {
 public:
  // Starts `binary` with --port 0 on a fresh temporary folder and waits for
  // its "listening on HOST:PORT" line (with `http`: also --http-port 0 and
  // its "http on HOST:PORT" line). extra_args go after the others (later
  // flags win), e.g. {"--io-batch-window-us=0"} for an A/B run.
  static Expected<SpawnedServer> start(const std::string& binary, const std::string& admin_token,
                                       std::uint32_t max_connections, std::uint32_t worker_threads,
                                       const std::vector<std::string>& extra_args = {}, bool http = false);
  SpawnedServer(SpawnedServer&& other) noexcept;
  SpawnedServer& operator=(SpawnedServer&&) = delete;
  ~SpawnedServer();

  pid_t pid() const { return pid_; }
  std::uint16_t port() const { return port_; }
  std::uint16_t http_port() const { return http_port_; }  // 0 without `http`
  // SIGTERM, then waits; returns the exit status.
  int stop();

 private:
  SpawnedServer() = default;
  pid_t pid_ = -1;
  std::uint16_t port_ = 0;
  std::uint16_t http_port_ = 0;
  std::string temp_dir_;
};

}  // namespace vlp::loadgen
