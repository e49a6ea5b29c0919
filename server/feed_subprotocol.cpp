#include "server/feed_subprotocol.h"

namespace vlp::server {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

FeedSubprotocols parse_feed_subprotocols(std::string_view header) {
  FeedSubprotocols out;
  std::size_t count = 0;
  while (!header.empty()) {
    const std::size_t comma = header.find(',');
    const std::string_view value = trim(header.substr(0, comma));
    header = comma == std::string_view::npos ? std::string_view{} : header.substr(comma + 1);
    if (value.empty()) continue;
    if (++count > kMaxFeedSubprotocols) {
      out.error = "Sec-WebSocket-Protocol offers more than " + std::to_string(kMaxFeedSubprotocols) + " values";
      return out;
    }
    if (value == kFeedSubprotocol) {
      out.offered_feed = true;
    } else if (value.substr(0, kFeedBearerPrefix.size()) == kFeedBearerPrefix) {
      // The message never repeats the value: it is a credential.
      if (!out.credential.empty()) {
        out.error = "Sec-WebSocket-Protocol carries more than one vlp.bearer. credential";
        return out;
      }
      out.credential = std::string(value.substr(kFeedBearerPrefix.size()));
      if (out.credential.empty()) {
        out.error = "Sec-WebSocket-Protocol's vlp.bearer. value has no credential after the prefix";
        return out;
      }
    }
  }
  if (!out.credential.empty() && !out.offered_feed) {
    out.error = "Sec-WebSocket-Protocol carries a vlp.bearer. credential but does not offer vlp.feed.v1, "
                "the protocol the server answers with";
  }
  return out;
}

}  // namespace vlp::server
