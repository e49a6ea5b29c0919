#include "server/http_router.h"

#include <array>
#include <optional>

namespace vlp::server {
namespace {

namespace http = boost::beast::http;

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

struct FixedRoute {
  std::string_view path;
  HttpRoute route;
};
constexpr std::array<FixedRoute, 5> kFixedRoutes = {{
    {"/metrics", HttpRoute::kMetrics},
    {"/healthz", HttpRoute::kHealthz},
    {"/readyz", HttpRoute::kReadyz},
    {"/api/v1/buildings", HttpRoute::kBuildings},
    {"/api/v1/sessions", HttpRoute::kSessions},
}};
constexpr std::string_view kBuildingsPrefix = "/api/v1/buildings/";

// The route of a path, whatever the method, or why there is none.
std::variant<RouteMatch, RouteRefusal> match_path(std::string_view path) {
  for (const FixedRoute& r : kFixedRoutes) {
    if (path == r.path) return RouteMatch{r.route, {}, {}};
  }
  if (path == "/" || path == "/map") return RouteMatch{HttpRoute::kWebRedirect, {}, {}};
  if (path.rfind(kWebFilesPrefix, 0) == 0) {
    return RouteMatch{HttpRoute::kWebFile, {}, std::string(path.substr(kWebFilesPrefix.size()))};
  }
  if (path.rfind(kBuildingsPrefix, 0) == 0) {
    const std::string_view rest = path.substr(kBuildingsPrefix.size());
    const std::size_t slash = rest.find('/');
    if (slash != std::string_view::npos && slash > 0) {
      const std::string_view what = rest.substr(slash + 1);
      std::optional<HttpRoute> route;
      if (what == "map") route = HttpRoute::kBuildingMap;
      if (what == "robots") route = HttpRoute::kBuildingRobots;
      if (what == "feed") route = HttpRoute::kBuildingFeed;
      if (route) {
        std::string building;
        if (!percent_decode(rest.substr(0, slash), building)) {
          return RouteRefusal{http::status::bad_request, "the building in the path has a bad percent-escape", {}};
        }
        if (building.size() > kMaxRoutedBuildingBytes) {
          return RouteRefusal{http::status::not_found,
                              "no building has a name longer than " + std::to_string(kMaxRoutedBuildingBytes) +
                                  " bytes",
                              {}};
        }
        return RouteMatch{*route, std::move(building), {}};
      }
    }
  }
  return RouteRefusal{http::status::not_found, "no endpoint at this path; see docs/server.md", {}};
}

}  // namespace

bool percent_decode(std::string_view in, std::string& out) {
  out.clear();
  out.reserve(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] != '%') {
      out += in[i];
      continue;
    }
    if (i + 2 >= in.size()) return false;
    const int hi = hex_value(in[i + 1]);
    const int lo = hex_value(in[i + 2]);
    if (hi < 0 || lo < 0) return false;
    const char c = static_cast<char>(hi * 16 + lo);
    if (c == '\0') return false;
    out += c;
    i += 2;
  }
  return true;
}

std::variant<RouteMatch, RouteRefusal> route_request(http::verb method, std::string_view target) {
  if (target.empty() || target.front() != '/') {
    return RouteRefusal{http::status::bad_request, "the request target must be a path starting with '/'", {}};
  }
  const std::string_view path = target.substr(0, target.find('?'));
  std::variant<RouteMatch, RouteRefusal> matched = match_path(path);
  if (std::holds_alternative<RouteRefusal>(matched)) return matched;
  if (method != http::verb::get && method != http::verb::head) {
    return RouteRefusal{http::status::method_not_allowed,
                        "method " + std::string(http::to_string(method)) + " is not allowed here; the API is read-only",
                        std::string(kAllowedMethods)};
  }
  return matched;
}

bool route_needs_credential(HttpRoute route) {
  switch (route) {
    case HttpRoute::kMetrics:
    case HttpRoute::kHealthz:
    case HttpRoute::kReadyz:
    case HttpRoute::kWebFile:
    case HttpRoute::kWebRedirect: return false;
    case HttpRoute::kBuildings:
    case HttpRoute::kBuildingMap:
    case HttpRoute::kSessions:
    case HttpRoute::kBuildingRobots:
    case HttpRoute::kBuildingFeed: return true;
  }
  return true;
}

}  // namespace vlp::server
