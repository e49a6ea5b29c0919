#include "server/http_service.h"

#include <algorithm>
#include <vector>

#include <boost/beast/websocket/rfc6455.hpp>
#include <spdlog/spdlog.h>

#include "server/build_info.h"
#include "server/feed_messages.h"
#include "server/feed_session.h"
#include "server/feed_subprotocol.h"
#include "server/handshake_budget.h"
#include "server/http_api.h"
#include "server/http_auth.h"
#include "server/http_router.h"
#include "server/process_metrics.h"
#include "server/wire_replies.h"

namespace vlp::server {
namespace {

namespace http = boost::beast::http;
using Clock = std::chrono::steady_clock;

HttpReply reply(HttpResponse response) { return HttpReply{std::move(response), {}, false, {}}; }

HttpResponse unauthorized(std::string_view message) {
  HttpResponse response = error_response(http::status::unauthorized, message);
  response.set(http::field::www_authenticate, "Bearer realm=\"vlp\"");
  return response;
}

// What a route reads, as the robot port's admin requests name it (auth/roles.h).
auth::Action read_action(HttpRoute route) {
  switch (route) {
    case HttpRoute::kBuildings:
    case HttpRoute::kBuildingMap: return auth::Action::kReadMaps;
    default: return auth::Action::kReadSessions;  // sessions, a building's robots and its feed
  }
}

// A listing as a credential limited to `scope` may see it.
template <typename T, typename BuildingOf>
std::vector<T> within(std::vector<T> rows, const std::string& scope, BuildingOf building_of) {
  if (scope.empty()) return rows;
  std::erase_if(rows, [&](const T& row) { return building_of(row) != scope; });
  return rows;
}

}  // namespace

HttpService::HttpService(ServerContext& context, std::function<bool()> draining, std::filesystem::path web_root)
    : context_(context), draining_(std::move(draining)), web_(std::move(web_root)) {}

std::string HttpService::metrics_text() const {
  const std::vector<MapVersionInfo> catalogue = context_.maps.catalogue();
  std::vector<std::pair<std::string, std::uint64_t>> versions;
  std::vector<std::string> buildings;
  for (const MapVersionInfo& info : catalogue) {
    versions.emplace_back(info.building, info.version);
    buildings.push_back(info.building);
  }
  std::string out = context_.metrics.render_prometheus(versions);
  render_building_counts(buildings, context_.building_counts.rows(), out);
  render_process_metrics(read_process_stats(), out);
  render_build_info(out);
  return out;
}

std::optional<HttpReply> HttpService::check_credential(std::string_view authorization, const RouteMatch& match,
                                                       HttpPeer& peer, std::string& scope) {
  CredentialThrottle& throttle = context_.credential_throttle;
  if (const auto lockout = throttle.locked_out(peer.address, Clock::now())) {
    const auto wait_s = std::chrono::ceil<std::chrono::seconds>(lockout->wait).count();
    if (lockout->first) {
      spdlog::warn("http: credentials from {} not checked: too many wrong credentials lately; it may try again in {} s",
                   peer.address, wait_s);
    }
    HttpResponse response =
        error_response(http::status::too_many_requests, "too many wrong credentials from " + peer.address +
                                                            " lately; try again in " + std::to_string(wait_s) + " s");
    response.set(http::field::retry_after, std::to_string(wait_s));
    return HttpReply{std::move(response), {}, true, {}};
  }
  ReadDecision decision =
      check_read_credential(authorization, read_action(match.route), match.building, *context_.authenticator);
  switch (decision.access) {
    case ReadAccess::kGranted: scope = std::move(decision.scope); return std::nullopt;
    case ReadAccess::kMissing:
    case ReadAccess::kMalformed: return reply(unauthorized(decision.message));
    case ReadAccess::kForbidden: return reply(error_response(http::status::forbidden, decision.message));
    case ReadAccess::kUnavailable: return reply(error_response(http::status::service_unavailable, decision.message));
    case ReadAccess::kDenied: break;
  }
  ++peer.credential_failures;
  const Clock::duration delay = throttle.failed(peer.address, peer.credential_failures, Clock::now());
  const bool last = peer.credential_failures >= kMaxCredentialFailuresPerConnection;
  spdlog::warn("http: wrong credential from {} ({} on this connection{}); answered after {} ms", peer.address,
               peer.credential_failures, last ? ", closed after it" : "",
               std::chrono::duration_cast<std::chrono::milliseconds>(delay).count());
  return HttpReply{unauthorized(decision.message), delay, last, {}};
}

bool HttpService::has_map(const std::string& building) const {
  const std::vector<MapVersionInfo> catalogue = context_.maps.catalogue();
  return std::any_of(catalogue.begin(), catalogue.end(),
                     [&](const MapVersionInfo& info) { return info.building == building; });
}

HttpResponse HttpService::readiness() const {
  Readiness r;
  r.maps = context_.maps.health();
  r.buildings = context_.maps.catalogue().size();
  r.draining = draining_ && draining_();
  return json_response(r.ready() ? http::status::ok : http::status::service_unavailable, readiness_json(r));
}

HttpResponse HttpService::building_map(const std::string& building) {
  // Only a building the store has is looked up: a request for a made-up
  // name never reaches the store. The map is read from the store once, and
  // then kept loaded and current like a building robots position in.
  std::shared_ptr<BuildingMapSlot> slot = has_map(building) ? context_.maps.find(building) : nullptr;
  const MapSnapshot snapshot = slot ? slot->current() : MapSnapshot{};
  if (!snapshot.map) return error_response(http::status::not_found, "building '" + building + "' has no map");
  return json_response(http::status::ok, building_map_json(building, *snapshot.map, snapshot.version));
}

HttpResponse HttpService::building_robots(const std::string& building) const {
  if (!has_map(building)) return error_response(http::status::not_found, "building '" + building + "' has no map");
  return json_response(http::status::ok,
                       building_robots_json(building, context_.robots.building(building), server_time_ns()));
}

HttpReply HttpService::building_feed(const HttpRequest& request, const std::string& building, bool answer_subprotocol,
                                     const HttpPeer& peer) {
  if (!has_map(building)) return reply(error_response(http::status::not_found, "building '" + building + "' has no map"));
  if (!boost::beast::websocket::is_upgrade(request)) {
    HttpResponse response = error_response(
        http::status::upgrade_required,
        "the feed is a WebSocket: send GET with Upgrade: websocket (docs/server.md \"Live feed\")");
    response.set(http::field::upgrade, "websocket");
    return reply(std::move(response));
  }
  // The snapshot first, so that a page starts populated; a position answered
  // between it and the subscription comes with the robot's next one.
  std::string snapshot = feed_snapshot_json(building, context_.robots.building(building), server_time_ns());
  std::string refusal;
  std::shared_ptr<FeedSubscription> subscription = context_.feed.subscribe(building, std::move(snapshot), refusal);
  if (!subscription) {
    spdlog::warn("http: feed of '{}' refused to {}: {}", building, peer.address, refusal);
    HttpResponse response = error_response(http::status::service_unavailable, refusal);
    response.set(http::field::retry_after, "5");
    return reply(std::move(response));
  }
  HttpReply upgrade = reply(HttpResponse{});
  upgrade.upgrade = [subscription, feed = &context_.feed, metrics = &context_.metrics,
                     feed_peer = FeedPeer{peer.address, answer_subprotocol}](boost::beast::tcp_stream stream,
                                                                             HttpRequest upgrade_request) {
    return serve_feed(std::move(stream), std::move(upgrade_request), subscription, *feed, *metrics, feed_peer);
  };
  return upgrade;
}

HttpReply HttpService::handle(const HttpRequest& request, HttpPeer& peer) {
  std::variant<RouteMatch, RouteRefusal> routed = route_request(request.method(), request.target());
  if (auto* refusal = std::get_if<RouteRefusal>(&routed)) {
    HttpResponse response = error_response(refusal->status, refusal->message);
    if (!refusal->allow.empty()) response.set(http::field::allow, refusal->allow);
    return reply(std::move(response));
  }
  const RouteMatch& match = std::get<RouteMatch>(routed);
  std::string scope;  // the building a credential is limited to
  const auto header = request.find(http::field::authorization);
  std::string authorization(header == request.end() ? std::string_view{} : std::string_view(header->value()));
  bool answer_subprotocol = false;
  if (match.route == HttpRoute::kBuildingFeed) {
    // A browser's WebSocket sends its credential as a subprotocol (feed_subprotocol.h).
    const auto offered = request.find(http::field::sec_websocket_protocol);
    if (offered != request.end()) {
      FeedSubprotocols protocols = parse_feed_subprotocols(offered->value());
      if (!protocols.error.empty()) return reply(error_response(http::status::bad_request, protocols.error));
      answer_subprotocol = protocols.offered_feed;
      if (authorization.empty() && !protocols.credential.empty()) authorization = "Bearer " + protocols.credential;
    }
  }
  if (route_needs_credential(match.route)) {
    if (std::optional<HttpReply> refused = check_credential(authorization, match, peer, scope)) {
      return std::move(*refused);
    }
  }
  const auto robots = [&] {
    return within(context_.robots.all(), scope, [](const RobotSnapshot& r) -> const std::string& { return r.building; });
  };
  switch (match.route) {
    case HttpRoute::kMetrics:
      return reply(text_response(http::status::ok, metrics_text(), "text/plain; version=0.0.4; charset=utf-8"));
    case HttpRoute::kHealthz: return reply(json_response(http::status::ok, health_json()));
    case HttpRoute::kReadyz: return reply(readiness());
    case HttpRoute::kBuildings:
      return reply(json_response(
          http::status::ok,
          buildings_json(within(context_.maps.catalogue(), scope,
                                [](const MapVersionInfo& m) -> const std::string& { return m.building; }),
                         robots())));
    case HttpRoute::kBuildingMap: return reply(building_map(match.building));
    case HttpRoute::kSessions:
      return reply(json_response(
          http::status::ok,
          sessions_json(within(context_.sessions.describe_all(), scope,
                               [](const v1::SessionInfo& s) -> const std::string& { return s.building(); }),
                        robots(), server_time_ns())));
    case HttpRoute::kBuildingRobots: return reply(building_robots(match.building));
    case HttpRoute::kBuildingFeed: return building_feed(request, match.building, answer_subprotocol, peer);
    case HttpRoute::kWebFile: {
      const auto tag = request.find(http::field::if_none_match);
      return reply(web_.serve(match.web_path, tag == request.end() ? std::string_view{} : std::string_view(tag->value())));
    }
    case HttpRoute::kWebRedirect: {
      // The page's relative URLs need the trailing slash.
      HttpResponse response = text_response(http::status::permanent_redirect, "", "text/plain; charset=utf-8");
      response.set(http::field::location, kWebFilesPrefix);
      add_web_security_headers(response);
      return reply(std::move(response));
    }
  }
  return reply(error_response(http::status::internal_server_error, "unrouted endpoint"));
}

}  // namespace vlp::server
