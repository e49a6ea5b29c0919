#include "tools/loadgen/server_process.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace vlp::loadgen {

Expected<ProcessSample> sample_process(pid_t pid) {
  ProcessSample sample;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return make_error(ErrorCode::kIoError, "cannot read /proc/" + std::to_string(pid) + "/stat");
  // Fields after the parenthesised command name; utime and stime are 14 and 15.
  const auto close = line.rfind(')');
  std::istringstream rest(line.substr(close + 2));
  std::vector<std::string> fields;
  for (std::string f; rest >> f;) fields.push_back(f);
  if (fields.size() < 13) return make_error(ErrorCode::kParseError, "short /proc stat line");
  const double ticks = static_cast<double>(sysconf(_SC_CLK_TCK));
  sample.cpu_s = (std::stod(fields[11]) + std::stod(fields[12])) / ticks;
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) sample.rss_kib = std::stoull(line.substr(6));
    if (line.rfind("VmHWM:", 0) == 0) sample.peak_rss_kib = std::stoull(line.substr(6));
  }
  return sample;
}

Expected<SpawnedServer> SpawnedServer::start(const std::string& binary, const std::string& admin_token,
                                             std::uint32_t max_connections, std::uint32_t worker_threads,
                                             const std::vector<std::string>& extra_args, bool http) {
  char pattern[] = "/tmp/vlp-loadgen-XXXXXX";
  if (mkdtemp(pattern) == nullptr) return make_error(ErrorCode::kIoError, "mkdtemp failed");
  SpawnedServer server;
  server.temp_dir_ = pattern;
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return make_error(ErrorCode::kIoError, "pipe failed");
  const std::string database = server.temp_dir_ + "/maps.db";
  const std::string connections = std::to_string(max_connections);
  const std::string workers = std::to_string(worker_threads);
  // argv built before fork(): the child only execs.
  std::vector<const char*> argv = {binary.c_str(),  "--port",          "0",
                                   "--listen",      "127.0.0.1",       "--database",
                                   database.c_str(), "--admin-token",  admin_token.c_str(),
                                   "--max-connections", connections.c_str(), "--worker-threads",
                                   workers.c_str(), "--log-level",     "warn"};
  if (http) {
    argv.push_back("--http-port");
    argv.push_back("0");
  }
  for (const std::string& arg : extra_args) argv.push_back(arg.c_str());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return make_error(ErrorCode::kIoError, "fork failed");
  if (pid == 0) {
    dup2(pipe_fds[1], STDOUT_FILENO);
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    execv(binary.c_str(), const_cast<char* const*>(argv.data()));
    std::perror("exec vlp-server");
    _exit(127);
  }
  close(pipe_fds[1]);
  server.pid_ = pid;
  FILE* out = fdopen(pipe_fds[0], "r");
  char buffer[256];
  while (out != nullptr && std::fgets(buffer, sizeof buffer, out) != nullptr) {
    const std::string text(buffer);
    const auto colon = text.rfind(':');
    if (colon == std::string::npos) continue;
    if (text.rfind("listening on ", 0) == 0) server.port_ = static_cast<std::uint16_t>(std::stoul(text.substr(colon + 1)));
    if (text.rfind("http on ", 0) == 0) server.http_port_ = static_cast<std::uint16_t>(std::stoul(text.substr(colon + 1)));
    if (server.port_ != 0 && (!http || server.http_port_ != 0)) break;
  }
  // The pipe stays open in the child; closing our end is fine once the port is known.
  if (out != nullptr) std::fclose(out);
  if (server.port_ == 0) return make_error(ErrorCode::kIoError, "vlp-server (" + binary + ") did not report its port");
  if (http && server.http_port_ == 0) {
    return make_error(ErrorCode::kIoError, "vlp-server (" + binary + ") did not report its HTTP port (\"http on\")");
  }
  return server;
}

SpawnedServer::SpawnedServer(SpawnedServer&& other) noexcept
    : pid_(other.pid_), port_(other.port_), http_port_(other.http_port_), temp_dir_(std::move(other.temp_dir_)) {
  other.pid_ = -1;
  other.temp_dir_.clear();
}

int SpawnedServer::stop() {
  if (pid_ <= 0) return 0;
  kill(pid_, SIGTERM);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
  return status;
}

SpawnedServer::~SpawnedServer() {
  stop();
  if (!temp_dir_.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(temp_dir_, ec);
  }
}

}  // namespace vlp::loadgen
