// What the HTTP side answers, request by request, against a ServerContext
// with an in-memory store: statuses, JSON bodies and errors, credentials
// and their throttle, and the answers' taps that feed the API and metrics.
#include "server/http_service.h"

#include <fstream>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "server/wire_answers.h"
#include "tests/server/fake_credentials.h"
#include "tests/server/fake_map_source.h"

namespace vlp::server {
namespace {

namespace http = boost::beast::http;
using nlohmann::json;

using test_support::FakeCredentials;

constexpr const char* kBootstrapToken = "http-test-bootstrap-admin-token";

ServerConfig test_config() {
  ServerConfig c;
  c.admin_token = kBootstrapToken;
  c.credential_throttle.first_delay_ms = 100;
  c.credential_throttle.max_failures_per_address = 4;
  return c;
}

std::shared_ptr<FakeSource> source_with_lab() {
  auto source = std::make_shared<FakeSource>();
  LedMap map;
  map.building = "lab";
  map.leds.push_back({1, 1500.0, Eigen::Vector3d(1.0, 2.0, 3.0), 0.15});
  map.leds.push_back({2, 2500.0, Eigen::Vector3d(4.0, 2.0, 3.0), 0.15});
  EXPECT_TRUE(source->put(map).ok());
  return source;
}

class HttpServiceTest : public ::testing::Test {
 protected:
  HttpServiceTest()
      : source(source_with_lab()),
        credentials(std::make_shared<FakeCredentials>()),
        reader(credentials->make("every-building-reader", auth::Role::kReadOnly, "")),
        context(test_config(), source, credentials, 1),
        service(context, [this] { return draining; }) {}

  // With the read-only credential of every building.
  HttpReply get(std::string target) { return get(std::move(target), "Bearer " + reader); }
  HttpReply get(std::string target, std::string authorization, http::verb method = http::verb::get) {
    HttpRequest request(method, target, 11);
    if (!authorization.empty()) request.set(http::field::authorization, authorization);
    return service.handle(request, peer);
  }
  static json body(const HttpReply& reply) { return json::parse(reply.response.body()); }
  static void expect_error(const HttpReply& reply, http::status status) {
    EXPECT_EQ(reply.response.result(), status);
    EXPECT_EQ(reply.response[http::field::content_type], "application/json");
    const json doc = body(reply);
    EXPECT_EQ(doc["error"]["code"], static_cast<unsigned>(status)) << doc;
    EXPECT_FALSE(doc["error"]["message"].get<std::string>().empty());
  }

  std::shared_ptr<FakeSource> source;
  std::shared_ptr<FakeCredentials> credentials;
  std::string reader;
  ServerContext context;
  bool draining = false;
  HttpService service;
  HttpPeer peer{"10.1.2.3", 0};
};

TEST_F(HttpServiceTest, HealthzAnswersWhileTheProcessServes) {
  const HttpReply r = get("/healthz", "");
  EXPECT_EQ(r.response.result(), http::status::ok);
  EXPECT_EQ(body(r)["status"], "ok");
}

TEST_F(HttpServiceTest, ReadyzOnceTheMapsAreKnownAndUntilDraining) {
  expect_error(get("/readyz", ""), http::status::service_unavailable);
  ASSERT_TRUE(context.maps.refresh().ok());
  const HttpReply ready = get("/readyz", "");
  EXPECT_EQ(ready.response.result(), http::status::ok);
  EXPECT_EQ(body(ready)["buildings"], 1);
  draining = true;
  const HttpReply drain = get("/readyz", "");
  expect_error(drain, http::status::service_unavailable);
  EXPECT_NE(body(drain)["error"]["message"].get<std::string>().find("draining"), std::string::npos);
  draining = false;
  source->failing = true;
  ++source->counter;
  ASSERT_FALSE(context.maps.refresh().ok());
  expect_error(get("/readyz", ""), http::status::service_unavailable);
}

TEST_F(HttpServiceTest, MetricsHaveProcessBuildAndZeroInitialisedSeries) {
  ASSERT_TRUE(context.maps.refresh().ok());
  const HttpReply r = get("/metrics", "");
  EXPECT_EQ(r.response.result(), http::status::ok);
  EXPECT_EQ(r.response[http::field::content_type], "text/plain; version=0.0.4; charset=utf-8");
  const std::string& text = r.response.body();
  for (const char* expected :
       {"vlp_frames_received_total 0\n", "vlp_errors_sent_total{code=\"bad_magic\"} 0\n",
        "vlp_errors_sent_total{code=\"survey_full\"} 0\n", "vlp_no_fix_total{reason=\"no_yaw\"} 0\n",
        "vlp_building_positions_total{building=\"lab\"} 0\n", "vlp_building_no_fix_total{building=\"lab\"} 0\n",
        "vlp_map_version{building=\"lab\"} 1\n", "process_cpu_seconds_total ", "process_resident_memory_bytes ",
        "process_open_fds ", "process_max_fds ", "process_start_time_seconds ", "vlp_build_info{version=\"",
        "# TYPE vlp_build_info gauge\n"}) {
    EXPECT_NE(text.find(expected), std::string::npos) << "missing: " << expected;
  }
  EXPECT_EQ(text.find("code=\"ok\""), std::string::npos) << "OK is no error";
}

TEST_F(HttpServiceTest, AnswersSentFeedTheRobotBoardAndTheBuildingCounts) {
  ASSERT_TRUE(context.maps.refresh().ok());
  auto track = context.robots.open("lab", "r1", 7, 1);
  WireAnswers answers(std::weak_ptr<ReplySink>(), context.metrics, {track, context.building_counts.of("lab"), nullptr, {}});
  PositionAnswer p;
  p.frame_id = 1;
  p.t_ns = 1'000;
  p.fix.pose = {1.25, 2.5, 0.0, 0.75};
  p.fix.led_ids = {1, 2};
  p.map_version = 1;
  answers.position(p);
  answers.no_fix(NoFixAnswer{2, 2'000, NoFixReason::kNoLed, "no light"});

  const std::string metrics = get("/metrics", "").response.body();
  EXPECT_NE(metrics.find("vlp_building_positions_total{building=\"lab\"} 1\n"), std::string::npos);
  EXPECT_NE(metrics.find("vlp_building_no_fix_total{building=\"lab\"} 1\n"), std::string::npos);

  const HttpReply robots = get("/api/v1/buildings/lab/robots");
  ASSERT_EQ(robots.response.result(), http::status::ok) << robots.response.body();
  const json doc = body(robots);
  ASSERT_EQ(doc["robots"].size(), 1u);
  const json& r1 = doc["robots"][0];
  EXPECT_EQ(r1["robot_id"], "r1");
  EXPECT_EQ(r1["vlp_fixes"], 1);
  EXPECT_EQ(r1["no_fixes"], 1);
  EXPECT_EQ(r1["position"]["pose"]["x_m"], 1.25);
  EXPECT_EQ(r1["position"]["led_ids"], json({1, 2}));
  EXPECT_EQ(r1["position"]["t_ns"], 1'000);
  EXPECT_GE(r1["position"]["age_s"].get<double>(), 0.0);
}

TEST_F(HttpServiceTest, TheApiNeedsAReadCredentialAsABearerToken) {
  ASSERT_TRUE(context.maps.refresh().ok());
  for (const char* target : {"/api/v1/buildings", "/api/v1/sessions", "/api/v1/buildings/lab/map",
                             "/api/v1/buildings/lab/robots"}) {
    const HttpReply missing = get(target, "");
    expect_error(missing, http::status::unauthorized);
    EXPECT_EQ(missing.response[http::field::www_authenticate], "Bearer realm=\"vlp\"");
    EXPECT_EQ(missing.delay.count(), 0) << "no credential is no guess";
    expect_error(get(target, "Basic YWRtaW46YWRtaW4="), http::status::unauthorized);
    EXPECT_EQ(get(target).response.result(), http::status::ok) << target;
    // The bootstrap token only makes credentials: it proves who it is
    // (no guess, not slowed) but reads nothing.
    const HttpReply bootstrap = get(target, std::string("Bearer ") + kBootstrapToken);
    expect_error(bootstrap, http::status::forbidden);
    EXPECT_EQ(bootstrap.delay.count(), 0);
  }
  EXPECT_EQ(peer.credential_failures, 0);
}

TEST_F(HttpServiceTest, ACredentialOfOneBuildingSeesThatBuildingOnly) {
  LedMap other;
  other.building = "annex";
  other.leds.push_back({7, 3500.0, Eigen::Vector3d(1.0, 1.0, 3.0), 0.15});
  ASSERT_TRUE(source->put(other).ok());
  ASSERT_TRUE(context.maps.refresh().ok());
  const std::string lab_reader = "Bearer " + credentials->make("lab-reader", auth::Role::kReadOnly, "lab");
  const json everything = body(get("/api/v1/buildings"));
  ASSERT_EQ(everything["buildings"].size(), 2u) << everything;
  const json mine = body(get("/api/v1/buildings", lab_reader));
  ASSERT_EQ(mine["buildings"].size(), 1u) << mine;
  EXPECT_EQ(mine["buildings"][0]["building"], "lab");
  EXPECT_EQ(get("/api/v1/buildings/lab/map", lab_reader).response.result(), http::status::ok);
  expect_error(get("/api/v1/buildings/annex/map", lab_reader), http::status::forbidden);
  expect_error(get("/api/v1/buildings/annex/robots", lab_reader), http::status::forbidden);
  const std::string robot = "Bearer " + credentials->make("lab-robots", auth::Role::kRobot, "lab");
  expect_error(get("/api/v1/buildings/lab/robots", robot), http::status::forbidden);
  EXPECT_EQ(peer.credential_failures, 0) << "a valid credential without the right is no guess";
}

TEST_F(HttpServiceTest, WrongTokensAreSlowedThenTheConnectionClosedThenTheAddressLockedOut) {
  ASSERT_TRUE(context.maps.refresh().ok());
  const HttpReply first = get("/api/v1/buildings", "Bearer guess-1");
  expect_error(first, http::status::unauthorized);
  EXPECT_GE(first.delay, std::chrono::milliseconds(100));
  EXPECT_FALSE(first.close);
  const HttpReply second = get("/api/v1/buildings", "Bearer guess-2");
  EXPECT_GT(second.delay, first.delay) << "doubled";
  const HttpReply third = get("/api/v1/buildings", "Bearer guess-3");
  EXPECT_TRUE(third.close) << "the third wrong token on a connection closes it";
  // A new connection from the same address: its 4th failure locks it out.
  peer = HttpPeer{"10.1.2.3", 0};
  expect_error(get("/api/v1/buildings", "Bearer guess-4"), http::status::unauthorized);
  const HttpReply locked = get("/api/v1/buildings");
  expect_error(locked, http::status::too_many_requests);
  EXPECT_FALSE(locked.response[http::field::retry_after].empty());
  EXPECT_TRUE(locked.close);
  // Another address is not affected; the operational endpoints never are.
  EXPECT_EQ(get("/metrics", "").response.result(), http::status::ok);
  peer = HttpPeer{"10.9.9.9", 0};
  EXPECT_EQ(get("/api/v1/buildings").response.result(), http::status::ok);
}

TEST_F(HttpServiceTest, BuildingsAndTheirMap) {
  ASSERT_TRUE(context.maps.refresh().ok());
  const json buildings = body(get("/api/v1/buildings"));
  ASSERT_EQ(buildings["buildings"].size(), 1u);
  EXPECT_EQ(buildings["buildings"][0]["building"], "lab");
  EXPECT_EQ(buildings["buildings"][0]["led_count"], 2);

  const HttpReply map = get("/api/v1/buildings/lab/map");
  ASSERT_EQ(map.response.result(), http::status::ok);
  const json doc = body(map);
  EXPECT_EQ(doc["map_version"], 1);
  ASSERT_EQ(doc["leds"].size(), 2u);
  EXPECT_EQ(doc["leds"][1]["frequency_hz"], 2500.0);
  EXPECT_EQ(doc["leds"][1]["x"], 4.0);

  const int gets = source->gets;
  expect_error(get("/api/v1/buildings/elsewhere/map"), http::status::not_found);
  expect_error(get("/api/v1/buildings/elsewhere/robots"), http::status::not_found);
  EXPECT_EQ(source->gets, gets) << "an unknown building never reaches the store";
}

TEST_F(HttpServiceTest, SessionsListIsEmptyWithoutSessions) {
  const HttpReply r = get("/api/v1/sessions");
  ASSERT_EQ(r.response.result(), http::status::ok);
  EXPECT_EQ(body(r), json({{"sessions", json::array()}}));
}

TEST_F(HttpServiceTest, TheWebMapNeedsNoCredentialAndTheRootRedirectsToIt) {
  const HttpReply off = get("/map/", "");
  expect_error(off, http::status::not_found);
  const HttpReply redirect = get("/", "");
  EXPECT_EQ(redirect.response.result(), http::status::permanent_redirect);
  EXPECT_EQ(redirect.response[http::field::location], "/map/");

  const std::filesystem::path root =
      std::filesystem::temp_directory_path() / ("vlp-http-web-" + std::to_string(::getpid()));
  std::filesystem::create_directories(root);
  std::ofstream(root / "index.html") << "<title>map</title>";
  HttpService with_page(context, [] { return false; }, root);
  HttpRequest request(http::verb::get, "/map/", 11);
  const HttpReply page = with_page.handle(request, peer);
  EXPECT_EQ(page.response.result(), http::status::ok);
  EXPECT_EQ(page.response.body(), "<title>map</title>");
  request.set(http::field::if_none_match, page.response[http::field::etag]);
  EXPECT_EQ(with_page.handle(request, peer).response.result(), http::status::not_modified);
  std::filesystem::remove_all(root);
}

TEST_F(HttpServiceTest, UnknownPathsAndOtherMethodsAreJsonErrors) {
  expect_error(get("/index.html"), http::status::not_found);
  const HttpReply post = get("/api/v1/buildings", "", http::verb::post);
  expect_error(post, http::status::method_not_allowed);
  EXPECT_EQ(post.response[http::field::allow], "GET, HEAD");
  expect_error(get("/api/v1/buildings/%zz/map"), http::status::bad_request);
}

}  // namespace
}  // namespace vlp::server
