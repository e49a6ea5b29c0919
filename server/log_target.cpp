#include "server/log_target.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <cstdlib>

#include <spdlog/sinks/stdout_color_sinks.h>

#include "server/journal_sink.h"

namespace vlp::server {

bool stderr_is_journal() {
  const char* stream = std::getenv("JOURNAL_STREAM");
  if (stream == nullptr) return false;
  std::uintmax_t device = 0;
  std::uintmax_t inode = 0;
  if (std::sscanf(stream, "%" SCNuMAX ":%" SCNuMAX, &device, &inode) != 2) return false;
  struct stat st {};
  if (::fstat(STDERR_FILENO, &st) != 0) return false;
  return static_cast<std::uintmax_t>(st.st_dev) == device && static_cast<std::uintmax_t>(st.st_ino) == inode;
}

LogTarget resolve_log_target(std::string_view setting) {
  if (setting == "journal") return LogTarget::kJournal;
  if (setting == "auto" && stderr_is_journal()) return LogTarget::kJournal;
  return LogTarget::kStderr;
}

std::shared_ptr<spdlog::logger> make_server_logger(const std::string& name, LogTarget target) {
  if (target == LogTarget::kJournal) {
    auto logger = std::make_shared<spdlog::logger>(name, std::make_shared<JournalSink>(name));
    // The journal keeps its own time stamp and the priority: the message alone.
    logger->set_pattern("%v");
    return logger;
  }
  auto logger = spdlog::stderr_color_mt(name);
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
  return logger;
}

}  // namespace vlp::server
