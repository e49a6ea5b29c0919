#pragma once
// An spdlog sink that writes each line to the systemd journal as a record
// of its own (sd_journal_sendv): MESSAGE, PRIORITY, SYSLOG_IDENTIFIER, and
// the session and robot the line names (log_fields.h) as SESSION=, PEER=
// and ROBOT_ID=, so that `journalctl -u vlp-server ROBOT_ID=r7` shows one
// robot's lines.
//
// Why not spdlog's own systemd_sink: it sends no fields but the message,
// priority and code location.
//
// Thread safety: as every spdlog sink (base_sink's mutex).

#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include <spdlog/sinks/base_sink.h>

namespace vlp::server {

// The fields of one record, "NAME=value" each; a pure function for tests.
std::vector<std::string> journal_fields(spdlog::level::level_enum level, std::string_view message,
                                        std::string_view identifier);

class JournalSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  explicit JournalSink(std::string identifier) : identifier_(std::move(identifier)) {}

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override;
  void flush_() override {}

 private:
  std::string identifier_;
};

}  // namespace vlp::server
