#pragma once
// Which endpoint a request is for, from its method and target alone:
//
//   GET /metrics                          Prometheus text (no credential)
//   GET /healthz                          the process serves (no credential)
//   GET /readyz                           ready for robots (no credential)
//   GET /api/v1/buildings                 buildings with a map
//   GET /api/v1/buildings/{b}/map         a building's LEDs
//   GET /api/v1/sessions                  live sessions
//   GET /api/v1/buildings/{b}/robots      each robot's latest position
//   GET /api/v1/buildings/{b}/feed        the live feed (a WebSocket upgrade)
//   GET /map/...                          the web map's files (no credential: web_files.h)
//   GET /, GET /map                       a redirect to /map/
//
// HEAD is allowed wherever GET is. The query string is ignored; {b} is
// percent-decoded; a web file's path is passed on as it came (web_files.h
// decodes and checks it). An unknown path is 404, a known path with another
// method 405 with an Allow header, a target that is not a path (or a bad
// percent-escape) 400.
//
// Thread safety: pure functions.

#include <cstddef>
#include <string>
#include <string_view>
#include <variant>

#include <ostream>  // before Beast: Boost 1.81's core/detail/string_view.hpp needs it and lacks it

#include <boost/beast/http/status.hpp>
#include <boost/beast/http/verb.hpp>

namespace vlp::server {

// Longer names are not buildings (recording/map_file.h allows 256 bytes).
inline constexpr std::size_t kMaxRoutedBuildingBytes = 256;
// Where the web map's files are.
inline constexpr std::string_view kWebFilesPrefix = "/map/";
// What a 405 names as allowed.
inline constexpr std::string_view kAllowedMethods = "GET, HEAD";

enum class HttpRoute {
  kMetrics,
  kHealthz,
  kReadyz,
  kBuildings,
  kBuildingMap,
  kSessions,
  kBuildingRobots,
  kBuildingFeed,
  kWebFile,
  kWebRedirect,
};

struct RouteMatch {
  HttpRoute route = HttpRoute::kHealthz;
  std::string building;  // kBuildingMap, kBuildingRobots, kBuildingFeed: decoded
  std::string web_path;  // kWebFile: the path below /map/, still percent-encoded
};

struct RouteRefusal {
  boost::beast::http::status status = boost::beast::http::status::not_found;
  std::string message;
  std::string allow;  // set for 405
};

std::variant<RouteMatch, RouteRefusal> route_request(boost::beast::http::verb method, std::string_view target);

// The JSON API needs a read credential (http_auth.h); the operational
// endpoints do not (a scraper, a load balancer's probe), nor do the web
// map's files (they hold no data).
bool route_needs_credential(HttpRoute route);

// "%41b" -> "Ab"; false for a bad escape or a decoded NUL.
bool percent_decode(std::string_view in, std::string& out);

}  // namespace vlp::server
