#include "server/process_metrics.h"

#include <unistd.h>

#include <charconv>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "server/descriptor_budget.h"
#include "server/prometheus_text.h"

namespace vlp::server {
namespace {

// /proc/self/stat is one line of a few hundred bytes; /proc/stat grows
// with the number of CPUs and interrupts.
constexpr std::size_t kMaxProcFileBytes = 1u << 20;

std::optional<std::string> read_proc_file(const char* path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string text;
  char buffer[4096];
  while (in && text.size() < kMaxProcFileBytes) {
    in.read(buffer, sizeof buffer);
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
  }
  return text;
}

bool parse_u64(std::string_view text, std::uint64_t& out) {
  const auto result = std::from_chars(text.data(), text.data() + text.size(), out);
  return result.ec == std::errc() && result.ptr == text.data() + text.size();
}

std::vector<std::string_view> split_spaces(std::string_view text) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\n')) ++i;
    const std::size_t start = i;
    while (i < text.size() && text[i] != ' ' && text[i] != '\n') ++i;
    if (i > start) out.push_back(text.substr(start, i - start));
  }
  return out;
}

std::optional<std::uint64_t> count_open_fds() {
  std::error_code ec;
  std::uint64_t n = 0;
  for (std::filesystem::directory_iterator it("/proc/self/fd", ec), end; !ec && it != end; it.increment(ec)) ++n;
  if (ec) return std::nullopt;
  // The iterator's own descriptor on /proc/self/fd is among them.
  return n > 0 ? n - 1 : 0;
}

}  // namespace

Expected<ProcStat> parse_proc_stat(std::string_view text) {
  const std::size_t close = text.rfind(')');
  if (close == std::string_view::npos) return make_error(ErrorCode::kParseError, "/proc stat: no ')' after the name");
  // After the name: field 3 (state) onwards.
  const std::vector<std::string_view> fields = split_spaces(text.substr(close + 1));
  constexpr std::size_t kFirst = 3;  // the number of fields[0]
  const auto field = [&](std::size_t number, std::uint64_t& out) -> Status {
    const std::size_t index = number - kFirst;
    if (index >= fields.size()) {
      return make_error(ErrorCode::kParseError, "/proc stat: field " + std::to_string(number) + " is missing");
    }
    if (!parse_u64(fields[index], out)) {
      return make_error(ErrorCode::kParseError, "/proc stat: field " + std::to_string(number) + " is '" +
                                                    std::string(fields[index]) + "', not a number");
    }
    return Status::Ok();
  };
  ProcStat stat;
  if (Status s = field(14, stat.utime_ticks); !s) return s.error();
  if (Status s = field(15, stat.stime_ticks); !s) return s.error();
  if (Status s = field(22, stat.starttime_ticks); !s) return s.error();
  if (Status s = field(23, stat.vsize_bytes); !s) return s.error();
  if (Status s = field(24, stat.rss_pages); !s) return s.error();
  return stat;
}

Expected<std::uint64_t> parse_boot_time(std::string_view proc_stat_text) {
  std::size_t line_start = 0;
  while (line_start < proc_stat_text.size()) {
    std::size_t line_end = proc_stat_text.find('\n', line_start);
    if (line_end == std::string_view::npos) line_end = proc_stat_text.size();
    const std::vector<std::string_view> words = split_spaces(proc_stat_text.substr(line_start, line_end - line_start));
    std::uint64_t value = 0;
    if (words.size() == 2 && words[0] == "btime" && parse_u64(words[1], value)) return value;
    line_start = line_end + 1;
  }
  return make_error(ErrorCode::kParseError, "/proc/stat: no 'btime' line");
}

ProcessStats process_stats_from(const ProcStat& stat, std::optional<std::uint64_t> boot_time_s,
                                std::uint64_t ticks_per_second, std::uint64_t page_bytes) {
  ProcessStats out;
  if (ticks_per_second > 0) {
    const double tick_s = 1.0 / static_cast<double>(ticks_per_second);
    out.cpu_seconds = static_cast<double>(stat.utime_ticks + stat.stime_ticks) * tick_s;
    if (boot_time_s) {
      out.start_time_seconds =
          static_cast<double>(*boot_time_s) + static_cast<double>(stat.starttime_ticks) * tick_s;
    }
  }
  out.resident_bytes = stat.rss_pages * page_bytes;
  out.virtual_bytes = stat.vsize_bytes;
  return out;
}

ProcessStats read_process_stats() {
  ProcessStats out;
  if (std::optional<std::string> text = read_proc_file("/proc/self/stat")) {
    if (Expected<ProcStat> stat = parse_proc_stat(*text)) {
      std::optional<std::uint64_t> boot;
      if (std::optional<std::string> system = read_proc_file("/proc/stat")) {
        if (Expected<std::uint64_t> b = parse_boot_time(*system)) boot = *b;
      }
      const long ticks = sysconf(_SC_CLK_TCK);
      const long page = sysconf(_SC_PAGESIZE);
      out = process_stats_from(*stat, boot, ticks > 0 ? static_cast<std::uint64_t>(ticks) : 0,
                               page > 0 ? static_cast<std::uint64_t>(page) : 0);
    }
  }
  out.open_fds = count_open_fds();
  if (Expected<std::uint64_t> limit = descriptor_soft_limit()) out.max_fds = *limit;
  return out;
}

void render_process_metrics(const ProcessStats& stats, std::string& out) {
  const auto family = [&out](const char* name, const char* type, const char* help, const auto& value) {
    if (!value) return;
    prometheus_header(out, name, type, help);
    prometheus_sample(out, name, "", *value);
  };
  family("process_cpu_seconds_total", "counter", "Total user and system CPU time spent in seconds.",
         stats.cpu_seconds);
  family("process_resident_memory_bytes", "gauge", "Resident memory size in bytes.", stats.resident_bytes);
  family("process_virtual_memory_bytes", "gauge", "Virtual memory size in bytes.", stats.virtual_bytes);
  family("process_open_fds", "gauge", "Number of open file descriptors.", stats.open_fds);
  family("process_max_fds", "gauge", "Maximum number of open file descriptors.", stats.max_fds);
  family("process_start_time_seconds", "gauge", "Start time of the process since unix epoch in seconds.",
         stats.start_time_seconds);
}

}  // namespace vlp::server
