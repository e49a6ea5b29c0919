#include "server/log_fields.h"

#include <optional>

namespace vlp::server {
namespace {

constexpr std::string_view kSessionStart = "[session ";
constexpr std::string_view kRobotInSession = " robot ";
constexpr std::string_view kRobotStart = "[robot ";

std::string escaped(std::string_view id) {
  std::string out;
  out.reserve(id.size());
  for (char c : id) {
    if (c == '\\' || c == ']') out += '\\';
    out += c;
  }
  return out;
}

// The escaped id at the start of `text`, unescaped, if an unescaped ']'
// ends it.
std::optional<std::string> id_before_bracket(std::string_view text) {
  std::string id;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == ']') return id;
    if (c == '\\' && i + 1 < text.size()) ++i;
    id += text[i];
  }
  return std::nullopt;
}

bool all_digits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

// rest: "12 10.0.0.5:51234 robot r7] ..." or "12 10.0.0.5:51234] ..."
LogSubject session_subject(std::string_view rest) {
  const std::size_t id_end = rest.find(' ');
  if (id_end == std::string_view::npos || !all_digits(rest.substr(0, id_end))) return {};
  LogSubject subject;
  subject.session = std::string(rest.substr(0, id_end));
  rest.remove_prefix(id_end + 1);
  const std::size_t peer_end = rest.find_first_of(" ]");
  if (peer_end == std::string_view::npos || peer_end == 0) return {};
  subject.peer = std::string(rest.substr(0, peer_end));
  rest.remove_prefix(peer_end);
  if (rest.front() == ']') return subject;
  if (!rest.starts_with(kRobotInSession)) return {};
  std::optional<std::string> robot = id_before_bracket(rest.substr(kRobotInSession.size()));
  if (!robot) return {};
  subject.robot_id = std::move(*robot);
  return subject;
}

}  // namespace

std::string session_log_tag(std::uint64_t session_id, std::string_view peer, std::string_view robot_id) {
  std::string tag = std::string(kSessionStart) + std::to_string(session_id) + " " + std::string(peer);
  if (!robot_id.empty()) tag += std::string(kRobotInSession) + escaped(robot_id);
  return tag + "]";
}

std::string robot_log_tag(std::string_view robot_id) { return std::string(kRobotStart) + escaped(robot_id) + "]"; }

LogSubject log_subject(std::string_view message) {
  if (message.starts_with(kSessionStart)) return session_subject(message.substr(kSessionStart.size()));
  if (!message.starts_with(kRobotStart)) return {};
  std::optional<std::string> robot = id_before_bracket(message.substr(kRobotStart.size()));
  if (!robot || robot->empty()) return {};
  LogSubject subject;
  subject.robot_id = std::move(*robot);
  return subject;
}

}  // namespace vlp::server
