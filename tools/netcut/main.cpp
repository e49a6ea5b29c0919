// vlp-netcut --to PORT [--cut-every-ms MS | --cut-every-bytes N] [--max-cuts K]
// A proxy on 127.0.0.1 in front of a server on 127.0.0.1:PORT that closes
// every connection through it each MS milliseconds (from the first
// connection) or each N bytes the clients sent, at most K times, as a
// dropped Wi-Fi link would. Prints "port P" once listening, then runs until
// SIGINT/SIGTERM. For scripts/determinism.sh: a replay through it has to
// give the answers of an unbroken one (docs/server.md, "A reconnect
// continues the session").
#include <csignal>
#include <cstdint>
#include <iostream>

#include <CLI/CLI.hpp>

#include "tools/netcut/cutting_proxy.h"

namespace {

constexpr int kMaxCuts = 1000;
constexpr int kMaxIntervalMs = 3'600'000;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"A TCP proxy that cuts every connection through it now and then"};
  int port = 0;
  int every_ms = 0;
  std::uint64_t every_bytes = 0;
  int max_cuts = 3;
  app.add_option("--to", port, "the server's port on 127.0.0.1")->required()->check(CLI::Range(1, 65535));
  auto* ms = app.add_option("--cut-every-ms", every_ms, "cut this often, from the first connection")
                 ->check(CLI::Range(1, kMaxIntervalMs));
  app.add_option("--cut-every-bytes", every_bytes, "cut each time the clients sent this many more bytes")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 40))
      ->excludes(ms);
  app.add_option("--max-cuts", max_cuts, "at most this many cuts")->check(CLI::Range(0, kMaxCuts))->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (every_ms == 0 && every_bytes == 0) {
    std::cerr << "vlp-netcut: give --cut-every-ms or --cut-every-bytes\n";
    return 2;
  }
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);  // the proxy's thread inherits the mask
  vlp::netcut::CuttingProxy proxy(static_cast<std::uint16_t>(port),
                                  vlp::netcut::CutRule{every_bytes, std::chrono::milliseconds(every_ms), max_cuts});
  std::cout << "port " << proxy.port() << std::endl;
  int signal = 0;
  sigwait(&signals, &signal);
  std::cout << "cuts " << proxy.cuts() << ", connections " << proxy.connections() << std::endl;
  return 0;
}
