#pragma once
// The session and robot a log line is about, written into the line by the
// server and read back out of it for the journal's fields (journal_sink.h).
// Two tags start a line:
//   "[session 12 10.0.0.5:51234 robot r7] ..."  a session (session.h)
//   "[robot r7] ..."                             a robot's positioning
//                                                (robot_pipeline.h, which
//                                                outlives its connections)
// Robot ids are any printable ASCII (handshake.h), so '\' and ']' in an id
// are written "\\" and "\]": the tag's end is never in doubt. Writer and
// reader live here together so that they cannot drift apart.
//
// Thread safety: pure functions.

#include <cstdint>
#include <string>
#include <string_view>

namespace vlp::server {

struct LogSubject {
  std::string session;   // "12"; empty if the line names no session
  std::string peer;      // "10.0.0.5:51234" (IPv6: "::1:51234")
  std::string robot_id;  // unescaped; empty before the handshake or if none
};

// "[session 12 10.0.0.5:51234 robot r7]", or "[session 12 10.0.0.5:51234]"
// without a robot id. The peer must hold no space and no ']' (an address
// and port as session.cpp writes them).
std::string session_log_tag(std::uint64_t session_id, std::string_view peer, std::string_view robot_id);
// "[robot r7]"
std::string robot_log_tag(std::string_view robot_id);

// Whom a line is about, from the tag it starts with; every field empty if
// it starts with neither.
LogSubject log_subject(std::string_view message);

}  // namespace vlp::server
