#pragma once
// Test helpers shared by the end-to-end admin tests: a scratch folder, the
// real vlp-server started on port 0, and vlp-admin run as a child process.
// VLP_SERVER_BINARY and VLP_ADMIN_BINARY come from tests/admin/CMakeLists.txt,
// VLP_TEST_CERTIFICATES_DIR (the test CA and server certificate) from
// tests/CMakeLists.txt: servers speak TLS unless a test asks for plain TCP.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace vlp::admin::testing {

class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "vlp-admin-test-") {
    std::random_device random;
    path_ = std::filesystem::temp_directory_path() /
            (prefix + std::to_string(::getpid()) + "-" + std::to_string(random()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline std::vector<char*> c_args(std::vector<std::string>& args) {
  std::vector<char*> out;
  for (std::string& a : args) out.push_back(a.data());
  out.push_back(nullptr);
  return out;
}

inline std::string test_certificate_file(const std::string& name) {
  return std::string(VLP_TEST_CERTIFICATES_DIR) + "/" + name;
}

// A ServerProcess's extra arguments for plain TCP (then vlp-admin needs
// VLP_PLAIN=1), followed by `more`.
inline std::vector<std::string> plain_tcp(std::vector<std::string> more = {}) {
  std::vector<std::string> args = {"--transport", "plain"};
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

struct AdminRun {
  int code = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs vlp-admin with `args`, no VLP_* variables inherited unless given;
// VLP_CA_FILE is the test CA unless `env` says VLP_PLAIN or VLP_CA_FILE.
inline AdminRun admin(const std::filesystem::path& scratch, std::vector<std::string> args,
               const std::vector<std::string>& env = {}) {
  bool transport_given = false;
  for (const std::string& e : env) transport_given |= e.rfind("VLP_PLAIN=", 0) == 0 || e.rfind("VLP_CA_FILE=", 0) == 0;
  const std::filesystem::path out = scratch / "admin.out";
  const std::filesystem::path err = scratch / "admin.err";
  args.insert(args.begin(), VLP_ADMIN_BINARY);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(o, STDOUT_FILENO);
    ::dup2(e, STDERR_FILENO);
    std::vector<std::string> environment = env;
    if (!transport_given) environment.push_back("VLP_CA_FILE=" + test_certificate_file("ca.pem"));
    environment.push_back("PATH=/usr/bin:/bin");
    ::execve(VLP_ADMIN_BINARY, c_args(args).data(), c_args(environment).data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  AdminRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// The value column of a `vlp-admin` METRIC/VALUE table row; empty if absent.
inline std::string table_value(const std::string& out, const std::string& metric) {
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(metric + "  ", 0) != 0) continue;
    const std::size_t end = line.find_last_not_of(' ');
    const std::size_t start = line.find_last_of(' ', end);
    return line.substr(start + 1, end - start);
  }
  return "";
}

// vlp-server on 127.0.0.1, port 0, over TLS with the test server
// certificate unless extra_args has plain_tcp(); the port comes from its
// "listening on" line. Stopped with SIGTERM (a graceful shutdown) when the test ends.
// Started with `bootstrap_token` as its bootstrap admin token, with which
// it then makes a server-admin credential, as an operator's first step
// (docs/admin-cli.md, "credentials"): admin_credential() is what the tests
// administer the server with.
class ServerProcess {
 public:
  // `extra_args` follow the defaults (and so win over them).
  ServerProcess(const std::filesystem::path& data_dir, const std::string& bootstrap_token,
                std::vector<std::string> extra_args = {})
      : data_dir_(data_dir), bootstrap_token_(bootstrap_token) {
    for (std::size_t i = 0; i + 1 < extra_args.size(); ++i) {
      plain_ |= extra_args[i] == "--transport" && extra_args[i + 1] == "plain";
    }
    if (!plain_) {
      extra_args.insert(extra_args.begin(), {"--tls-certificate-file", test_certificate_file("server.pem"),
                                             "--tls-private-key-file", test_certificate_file("server.key")});
    }
    int out[2];
    if (::pipe(out) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      ::close(out[0]);
      ::close(out[1]);
      // Logs to stderr would interleave with the test's; keep them in a file.
      const std::string log = (data_dir / "server.log").string();
      // Appended: a restarted server's log follows the one before it.
      const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (log_fd >= 0) ::dup2(log_fd, STDERR_FILENO);
      std::vector<std::string> args = {VLP_SERVER_BINARY, "--listen",      "127.0.0.1",  "--port",
                                       "0",               "--data-dir",    data_dir.string(), "--admin-token",
                                       bootstrap_token,   "--map-poll-ms", "100"};
      args.insert(args.end(), extra_args.begin(), extra_args.end());
      ::execv(VLP_SERVER_BINARY, c_args(args).data());
      ::_exit(127);
    }
    ::close(out[1]);
    out_fd_ = out[0];
    port_ = wait_for_port(std::chrono::seconds(30));
    if (port_ > 0) admin_credential_ = admin_credential_of_data_dir();
  }

  // A credential made with the bootstrap token: its token, or "" (then
  // last_make() says why).
  std::string make_credential(const std::string& role, const std::string& building, const std::string& name) {
    std::vector<std::string> args = {"--server", address(), "--token", bootstrap_token_, "credentials", "make",
                                     "--role", role, "--name", name};
    if (!building.empty()) args.insert(args.end(), {"--building", building});
    last_make_ = admin(data_dir_, args, client_env());
    if (last_make_.code != 0 || last_make_.out.size() < 2) return "";
    return last_make_.out.substr(0, last_make_.out.find('\n'));
  }
  const AdminRun& last_make() const { return last_make_; }
  const std::string& admin_credential() const { return admin_credential_; }
  const std::string& bootstrap_token() const { return bootstrap_token_; }

  ~ServerProcess() { stop(); }

  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 100; ++i) {  // up to 10 s for the graceful shutdown
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        break;
      }
      ::usleep(100'000);
    }
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
    if (out_fd_ >= 0) ::close(out_fd_);
    out_fd_ = -1;
  }

  // SIGKILL: no shutdown, no flush, no destructor (the fault tests).
  void kill_hard() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
    if (out_fd_ >= 0) ::close(out_fd_);
    out_fd_ = -1;
  }

  // What vlp-admin needs in its environment to reach this server.
  std::vector<std::string> client_env() const {
    if (plain_) return {"VLP_PLAIN=1"};
    return {"VLP_CA_FILE=" + test_certificate_file("ca.pem")};
  }

  int port() const { return port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }

 private:
  int wait_for_port(std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::string seen;
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{out_fd_, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      char buffer[256];
      const ssize_t n = ::read(out_fd_, buffer, sizeof buffer);
      if (n <= 0) return 0;  // the server exited
      seen.append(buffer, static_cast<std::size_t>(n));
      const std::size_t at = seen.find("listening on ");
      const std::size_t eol = at == std::string::npos ? at : seen.find('\n', at);
      if (eol != std::string::npos) {
        const std::string line = seen.substr(at, eol - at);
        return std::stoi(line.substr(line.rfind(':') + 1));
      }
    }
    return 0;
  }

  // A server restarted on the same data keeps its credentials: the one made
  // at the first start is kept beside the store (its name is taken now).
  std::string admin_credential_of_data_dir() {
    const std::filesystem::path kept = data_dir_ / "test-admin.credential";
    if (std::filesystem::exists(kept)) return slurp(kept);
    std::string made = make_credential("server-admin", "", "test-admin");
    if (!made.empty()) std::ofstream(kept) << made;
    return made;
  }

  std::filesystem::path data_dir_;
  std::string bootstrap_token_;
  std::string admin_credential_;
  AdminRun last_make_;
  pid_t pid_ = -1;
  int out_fd_ = -1;
  int port_ = 0;
  bool plain_ = false;
};

}  // namespace vlp::admin::testing
