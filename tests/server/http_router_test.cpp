// Routing from method and target alone: 404, 405 with Allow, 400, decoding.
#include "server/http_router.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

namespace http = boost::beast::http;

RouteMatch routed(http::verb method, std::string_view target) {
  auto r = route_request(method, target);
  if (auto* refusal = std::get_if<RouteRefusal>(&r)) {
    ADD_FAILURE() << target << ": refused " << static_cast<unsigned>(refusal->status) << " " << refusal->message;
    return {};
  }
  return std::get<RouteMatch>(r);
}

RouteRefusal refused(http::verb method, std::string_view target) {
  auto r = route_request(method, target);
  if (std::holds_alternative<RouteMatch>(r)) {
    ADD_FAILURE() << target << ": routed";
    return {};
  }
  return std::get<RouteRefusal>(r);
}

TEST(HttpRouter, EveryEndpointIsRouted) {
  EXPECT_EQ(routed(http::verb::get, "/metrics").route, HttpRoute::kMetrics);
  EXPECT_EQ(routed(http::verb::get, "/healthz").route, HttpRoute::kHealthz);
  EXPECT_EQ(routed(http::verb::get, "/readyz").route, HttpRoute::kReadyz);
  EXPECT_EQ(routed(http::verb::get, "/api/v1/buildings").route, HttpRoute::kBuildings);
  EXPECT_EQ(routed(http::verb::get, "/api/v1/sessions").route, HttpRoute::kSessions);
  const RouteMatch map = routed(http::verb::get, "/api/v1/buildings/lab-a/map");
  EXPECT_EQ(map.route, HttpRoute::kBuildingMap);
  EXPECT_EQ(map.building, "lab-a");
  const RouteMatch robots = routed(http::verb::head, "/api/v1/buildings/lab-a/robots");
  EXPECT_EQ(robots.route, HttpRoute::kBuildingRobots);
  EXPECT_EQ(robots.building, "lab-a");
}

TEST(HttpRouter, TheWebMapsFilesAndItsRedirect) {
  EXPECT_EQ(routed(http::verb::get, "/map/").route, HttpRoute::kWebFile);
  EXPECT_EQ(routed(http::verb::get, "/map/").web_path, "");
  // Still encoded: web_files.h decodes and checks it.
  EXPECT_EQ(routed(http::verb::head, "/map/vendor/%2e%2e/app.js?v=2").web_path, "vendor/%2e%2e/app.js");
  EXPECT_EQ(routed(http::verb::get, "/").route, HttpRoute::kWebRedirect);
  EXPECT_EQ(routed(http::verb::get, "/map").route, HttpRoute::kWebRedirect);
  EXPECT_EQ(refused(http::verb::post, "/map/").status, http::status::method_not_allowed);
  EXPECT_FALSE(route_needs_credential(HttpRoute::kWebFile));
  EXPECT_FALSE(route_needs_credential(HttpRoute::kWebRedirect));
}

TEST(HttpRouter, TheQueryIsIgnoredAndTheBuildingDecoded) {
  EXPECT_EQ(routed(http::verb::get, "/metrics?name[]=x").route, HttpRoute::kMetrics);
  EXPECT_EQ(routed(http::verb::get, "/api/v1/buildings/hall%20B%2F2/robots?since=0").building, "hall B/2");
}

TEST(HttpRouter, UnknownPathsAre404) {
  for (const char* target : {"/mapx", "/metrics/", "/api/v1", "/api/v1/buildings/", "/api/v1/buildings//map",
                             "/api/v1/buildings/a/leds", "/api/v1/buildings/a/map/x", "/api/v2/sessions",
                             "/METRICS"}) {
    EXPECT_EQ(refused(http::verb::get, target).status, http::status::not_found) << target;
  }
  EXPECT_EQ(refused(http::verb::get, "/api/v1/buildings/" + std::string(kMaxRoutedBuildingBytes + 1, 'b') + "/map")
                .status,
            http::status::not_found);
}

TEST(HttpRouter, OtherMethodsAre405WithAllow) {
  for (http::verb method : {http::verb::post, http::verb::put, http::verb::delete_, http::verb::patch}) {
    const RouteRefusal r = refused(method, "/api/v1/buildings");
    EXPECT_EQ(r.status, http::status::method_not_allowed);
    EXPECT_EQ(r.allow, "GET, HEAD");
  }
  // An unknown path stays 404 whatever the method.
  EXPECT_EQ(refused(http::verb::post, "/nothing").status, http::status::not_found);
}

TEST(HttpRouter, BadTargetsAre400) {
  EXPECT_EQ(refused(http::verb::get, "http://example.com/metrics").status, http::status::bad_request);
  EXPECT_EQ(refused(http::verb::get, "*").status, http::status::bad_request);
  EXPECT_EQ(refused(http::verb::get, "/api/v1/buildings/a%2/map").status, http::status::bad_request);
  EXPECT_EQ(refused(http::verb::get, "/api/v1/buildings/a%00/map").status, http::status::bad_request);
}

TEST(HttpRouter, OnlyTheJsonApiNeedsACredential) {
  EXPECT_FALSE(route_needs_credential(HttpRoute::kMetrics));
  EXPECT_FALSE(route_needs_credential(HttpRoute::kHealthz));
  EXPECT_FALSE(route_needs_credential(HttpRoute::kReadyz));
  EXPECT_TRUE(route_needs_credential(HttpRoute::kBuildings));
  EXPECT_TRUE(route_needs_credential(HttpRoute::kBuildingMap));
  EXPECT_TRUE(route_needs_credential(HttpRoute::kSessions));
  EXPECT_TRUE(route_needs_credential(HttpRoute::kBuildingRobots));
}

TEST(HttpRouter, PercentDecoding) {
  std::string out;
  EXPECT_TRUE(percent_decode("a%41%62c", out));
  EXPECT_EQ(out, "aAbc");
  EXPECT_FALSE(percent_decode("%", out));
  EXPECT_FALSE(percent_decode("%4", out));
  EXPECT_FALSE(percent_decode("%zz", out));
}

}  // namespace
}  // namespace vlp::server
