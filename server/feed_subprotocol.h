#pragma once
// The live feed's credential as a browser can send it. Browsers cannot set
// Authorization on a WebSocket, so the feed also takes the credential as a
// Sec-WebSocket-Protocol value:
//
//   Sec-WebSocket-Protocol: vlp.feed.v1, vlp.bearer.<credential>
//
// and answers with "vlp.feed.v1" (a browser requires the server to pick one
// of the values it offered, so vlp.feed.v1 must be offered beside the
// credential). Chosen over an access_token query parameter because a URL is
// what proxies, access logs, browser history and this server's own request
// log keep; a header is kept by none of them. Credentials (vlp1.<hex>.<base64url>)
// are HTTP tokens, so they fit a subprotocol value as they are.
//
// Thread safety: pure functions.

#include <cstddef>
#include <string>
#include <string_view>

namespace vlp::server {

inline constexpr std::string_view kFeedSubprotocol = "vlp.feed.v1";
inline constexpr std::string_view kFeedBearerPrefix = "vlp.bearer.";
// More offered values than this are not a feed client.
inline constexpr std::size_t kMaxFeedSubprotocols = 8;

struct FeedSubprotocols {
  bool offered_feed = false;  // vlp.feed.v1 offered: answer with it
  std::string credential;     // from vlp.bearer.<credential>; empty if none
  std::string error;          // not empty: the header is refused (400) for this reason
};

// Reads a Sec-WebSocket-Protocol header (comma-separated values).
FeedSubprotocols parse_feed_subprotocols(std::string_view header);

}  // namespace vlp::server
