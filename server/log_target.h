#pragma once
// Where vlp-server's log lines go (config log_target, --log-target):
//   "stderr"   text lines with a time stamp (a terminal, a test, a file);
//   "journal"  the systemd journal with fields (journal_sink.h);
//   "auto"     the journal when stderr is connected to it, else stderr.
// systemd says so in JOURNAL_STREAM ("<device>:<inode>" of the stream it
// gave the service, systemd.exec(5)); it is compared with stderr's own, so
// a child whose stderr was redirected (a test's log file) writes there.
//
// Thread safety: make_server_logger once at start, before other threads.

#include <memory>
#include <string>
#include <string_view>

#include <spdlog/logger.h>

namespace vlp::server {

enum class LogTarget { kStderr, kJournal };

// JOURNAL_STREAM names the device and inode of file descriptor 2.
bool stderr_is_journal();

// "journal", or "auto" when stderr_is_journal(): kJournal; else kStderr
// (validate() in server_config.h refuses any other setting).
LogTarget resolve_log_target(std::string_view setting);

// The logger for `target`, named `name` (also the journal's SYSLOG_IDENTIFIER).
std::shared_ptr<spdlog::logger> make_server_logger(const std::string& name, LogTarget target);

}  // namespace vlp::server
