// process_* metrics from fixed /proc texts, and this process's own.
#include "server/process_metrics.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

// A real line of /proc/<pid>/stat, its name made hostile: spaces and ')'.
constexpr const char* kStat =
    "1105 (vlp) (x y)) R 1101 1101 21026 0 -1 4194304 100 0 0 0 250 50 0 0 20 0 1 0 2521646 3133440 410 "
    "18446744073709551615 94380859043840 94380859063721 140736789219872 0 0 0 0 0 0 0 0 0 17 1 0 0 0 0 0\n";

TEST(ProcessMetrics, ParsesTheFieldsAfterTheLastParenthesis) {
  Expected<ProcStat> stat = parse_proc_stat(kStat);
  ASSERT_TRUE(stat.ok()) << stat.error().message;
  EXPECT_EQ(stat->utime_ticks, 250u);
  EXPECT_EQ(stat->stime_ticks, 50u);
  EXPECT_EQ(stat->starttime_ticks, 2521646u);
  EXPECT_EQ(stat->vsize_bytes, 3133440u);
  EXPECT_EQ(stat->rss_pages, 410u);
}

TEST(ProcessMetrics, RefusesTruncatedOrGarbledStat) {
  EXPECT_FALSE(parse_proc_stat("").ok());
  EXPECT_FALSE(parse_proc_stat("1 (x) R 1 2 3").ok());
  EXPECT_FALSE(parse_proc_stat("1 (x) R 1 1 1 0 -1 4 1 0 0 0 abc 50 0 0 20 0 1 0 5 6 7").ok());
}

TEST(ProcessMetrics, BootTime) {
  Expected<std::uint64_t> boot = parse_boot_time("cpu  1 2 3\nintr 5 6\nbtime 1797466723\nprocesses 9\n");
  ASSERT_TRUE(boot.ok());
  EXPECT_EQ(*boot, 1797466723u);
  EXPECT_FALSE(parse_boot_time("cpu 1 2\n").ok());
}

TEST(ProcessMetrics, StatsInSecondsAndBytes) {
  Expected<ProcStat> stat = parse_proc_stat(kStat);
  ASSERT_TRUE(stat.ok());
  const ProcessStats s = process_stats_from(*stat, 1797466723u, 100, 4096);
  EXPECT_DOUBLE_EQ(*s.cpu_seconds, 3.0);
  EXPECT_EQ(*s.resident_bytes, 410u * 4096u);
  EXPECT_EQ(*s.virtual_bytes, 3133440u);
  EXPECT_DOUBLE_EQ(*s.start_time_seconds, 1797466723.0 + 25216.46);
}

TEST(ProcessMetrics, RendersWhatIsKnown) {
  ProcessStats s;
  s.cpu_seconds = 1.5;
  s.open_fds = 12;
  s.start_time_seconds = 1797466723.25;
  std::string out;
  render_process_metrics(s, out);
  EXPECT_NE(out.find("# TYPE process_cpu_seconds_total counter\nprocess_cpu_seconds_total 1.5\n"), std::string::npos)
      << out;
  EXPECT_NE(out.find("process_open_fds 12\n"), std::string::npos);
  EXPECT_NE(out.find("process_start_time_seconds 1797466723.25\n"), std::string::npos) << "no digits lost";
  EXPECT_EQ(out.find("process_max_fds"), std::string::npos) << "unknown: not rendered";
}

TEST(ProcessMetrics, ThisProcess) {
  const ProcessStats s = read_process_stats();
  ASSERT_TRUE(s.cpu_seconds && s.resident_bytes && s.open_fds && s.max_fds && s.start_time_seconds);
  EXPECT_GT(*s.resident_bytes, 1u << 20);
  EXPECT_GE(*s.open_fds, 3u);
  EXPECT_GE(*s.max_fds, *s.open_fds);
  EXPECT_GT(*s.start_time_seconds, 1.5e9);
}

}  // namespace
}  // namespace vlp::server
