// vlp-stall-probe: does this machine freeze when it is busy? Spins
// --spin-threads threads, each busy for --duty of every millisecond, while
// one more thread sleeps 1 ms at a time and reports each sleep that took
// longer than --report-ms. On a machine that really has its cores this
// prints nothing; on a VM whose host caps its CPU time per period, the
// freezes show up once the spinners ask for more than the cap (on the
// machine of docs/benchmarks.md: freezes of ~100 ms once both cores are
// asked for ~90 % of their time). The 300-robot benchmark needs ~1.5-1.7
// of its 2 cores, so such freezes land straight in its p99.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

namespace {

using Clock = std::chrono::steady_clock;

void spin(double duty, Clock::time_point until, std::atomic<bool>& stop) {
  const auto busy = std::chrono::duration<double, std::micro>(1000.0 * duty);
  const auto idle = std::chrono::duration<double, std::micro>(1000.0 * (1.0 - duty));
  while (!stop.load(std::memory_order_relaxed) && Clock::now() < until) {
    const auto slice = Clock::now();
    while (Clock::now() - slice < busy) {
    }
    if (idle.count() > 0) std::this_thread::sleep_for(idle);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vlp-stall-probe: reports freezes of this machine while some threads keep it busy"};
  int spin_threads = 2;
  double duty = 1.0;
  double seconds = 10.0;
  double report_ms = 10.0;
  app.add_option("--spin-threads", spin_threads, "busy threads (0: only watch)")->check(CLI::Range(0, 64));
  app.add_option("--duty", duty, "busy fraction of each millisecond per thread")->check(CLI::Range(0.0, 1.0));
  app.add_option("--seconds", seconds, "how long to watch")->check(CLI::Range(0.1, 3600.0));
  app.add_option("--report-ms", report_ms, "report 1 ms sleeps longer than this")->check(CLI::Range(1.0, 10000.0));
  CLI11_PARSE(app, argc, argv);

  const auto start = Clock::now();
  const auto until = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  std::atomic<bool> stop{false};
  std::vector<std::thread> spinners;
  for (int i = 0; i < spin_threads; ++i) spinners.emplace_back(spin, duty, until, std::ref(stop));

  int stalls = 0;
  double stalled_ms = 0.0, worst_ms = 0.0;
  while (Clock::now() < until) {
    const auto before = Clock::now();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const double took_ms = std::chrono::duration<double, std::milli>(Clock::now() - before).count();
    if (took_ms > report_ms) {
      ++stalls;
      stalled_ms += took_ms;
      if (took_ms > worst_ms) worst_ms = took_ms;
      std::printf("%8.3f s: a 1 ms sleep took %.1f ms\n",
                  std::chrono::duration<double>(before - start).count(), took_ms);
    }
  }
  stop = true;
  for (auto& t : spinners) t.join();
  std::printf("%d spinning threads at duty %.2f for %.1f s: %d sleeps over %.0f ms, %.0f ms in all, worst %.1f ms\n",
              spin_threads, duty, seconds, stalls, report_ms, stalled_ms, worst_ms);
  return 0;
}
