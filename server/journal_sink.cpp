#include "server/journal_sink.h"

#include <sys/uio.h>
#include <syslog.h>

#include <cstdio>

#include <systemd/sd-journal.h>

#include "server/log_fields.h"

namespace vlp::server {
namespace {

int syslog_priority(spdlog::level::level_enum level) {
  switch (level) {
    case spdlog::level::trace:
    case spdlog::level::debug:
      return LOG_DEBUG;
    case spdlog::level::info:
      return LOG_INFO;
    case spdlog::level::warn:
      return LOG_WARNING;
    case spdlog::level::err:
      return LOG_ERR;
    case spdlog::level::critical:
      return LOG_CRIT;
    default:
      return LOG_INFO;
  }
}

}  // namespace

std::vector<std::string> journal_fields(spdlog::level::level_enum level, std::string_view message,
                                        std::string_view identifier) {
  std::vector<std::string> fields;
  fields.push_back("MESSAGE=" + std::string(message));
  fields.push_back("PRIORITY=" + std::to_string(syslog_priority(level)));
  fields.push_back("SYSLOG_IDENTIFIER=" + std::string(identifier));
  const LogSubject subject = log_subject(message);
  if (!subject.session.empty()) fields.push_back("SESSION=" + subject.session);
  if (!subject.peer.empty()) fields.push_back("PEER=" + subject.peer);
  if (!subject.robot_id.empty()) fields.push_back("ROBOT_ID=" + subject.robot_id);
  return fields;
}

void JournalSink::sink_it_(const spdlog::details::log_msg& msg) {
  const std::string_view message(msg.payload.data(), msg.payload.size());
  const std::vector<std::string> fields = journal_fields(msg.level, message, identifier_);
  std::vector<iovec> parts;
  parts.reserve(fields.size());
  for (const std::string& f : fields) parts.push_back(iovec{const_cast<char*>(f.data()), f.size()});
  // sd_journal_sendv takes values with newlines as they are (no printf
  // formatting, unlike sd_journal_send). If the journal cannot take the
  // line, it still goes somewhere: stderr, which systemd also reads.
  if (sd_journal_sendv(parts.data(), static_cast<int>(parts.size())) < 0) {
    std::fprintf(stderr, "%.*s\n", static_cast<int>(message.size()), message.data());
  }
}

}  // namespace vlp::server
