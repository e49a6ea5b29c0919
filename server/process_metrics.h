#pragma once
// The standard process_* metrics Prometheus clients export, read from
// /proc (proc(5)): CPU time, resident and virtual memory, open and maximum
// descriptors, start time. The parsers take the files' text, so that tests
// give them fixed input; read_process_stats() reads this process's.
//
// Thread safety: pure functions, except read_process_stats (reads /proc).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/expected.h"

namespace vlp::server {

// The fields of /proc/<pid>/stat that the metrics need.
struct ProcStat {
  std::uint64_t utime_ticks = 0;      // field 14
  std::uint64_t stime_ticks = 0;      // field 15
  std::uint64_t starttime_ticks = 0;  // field 22: after boot
  std::uint64_t vsize_bytes = 0;      // field 23
  std::uint64_t rss_pages = 0;        // field 24
};
// The process's name (field 2) may hold spaces and parentheses: fields are
// counted from its last ')'.
Expected<ProcStat> parse_proc_stat(std::string_view text);
// The "btime" line of /proc/stat: boot time in seconds since 1970.
Expected<std::uint64_t> parse_boot_time(std::string_view proc_stat_text);

struct ProcessStats {
  std::optional<double> cpu_seconds;
  std::optional<std::uint64_t> resident_bytes;
  std::optional<std::uint64_t> virtual_bytes;
  std::optional<std::uint64_t> open_fds;
  std::optional<std::uint64_t> max_fds;
  std::optional<double> start_time_seconds;  // since 1970
};

// The stats from the files' texts and the system's constants.
ProcessStats process_stats_from(const ProcStat& stat, std::optional<std::uint64_t> boot_time_s,
                                 std::uint64_t ticks_per_second, std::uint64_t page_bytes);

// This process's; a piece /proc does not give stays empty (and unrendered).
ProcessStats read_process_stats();

// Appends process_cpu_seconds_total, process_resident_memory_bytes,
// process_virtual_memory_bytes, process_open_fds, process_max_fds and
// process_start_time_seconds (those that are known).
void render_process_metrics(const ProcessStats& stats, std::string& out);

}  // namespace vlp::server
