#pragma once
// What the HTTP side answers (docs/server.md "HTTP"): routes a request
// (http_router.h), checks the read credential of the JSON API
// (http_auth.h, throttled per source address like the robot port's
// credentials: credential_throttle.h), and renders the answer from the
// server's thread-safe snapshots: the metrics' atomics, the map registry's
// catalogue and slots, the session registry's descriptions and the robot
// board; GET /api/v1/buildings/{b}/feed upgrades to the live feed
// (feed_session.h) after the same credential check; /map/ serves the web
// map's files (web_files.h). Nothing here waits for
// a session, a pipeline or the I/O thread.
//
// Thread safety: handle() may be called from any thread; the HTTP server
// calls it on its own thread (http_server.h).

#include <filesystem>
#include <functional>
#include <string>

#include "server/http_request.h"
#include "server/http_response.h"
#include "server/http_router.h"
#include "server/server_context.h"
#include "server/web_files.h"

namespace vlp::server {

class HttpService {
 public:
  // `draining`: true once the server began shutting down; `web_root`: the
  // web map's files ("" = the page is off).
  HttpService(ServerContext& context, std::function<bool()> draining, std::filesystem::path web_root = {});

  HttpReply handle(const HttpRequest& request, HttpPeer& peer);

  // The /metrics body: the server's metrics, per-building counts,
  // process_* and vlp_build_info.
  std::string metrics_text() const;

 private:
  // A refusal if the request may not read; nullopt if the request's credential may read `match`; then `scope` is
  // the building it is limited to ("" = every building).
  std::optional<HttpReply> check_credential(std::string_view authorization, const RouteMatch& match, HttpPeer& peer,
                                            std::string& scope);
  // 426 without an Upgrade; else a subscription of the hub and the upgrade
  // that serves it (feed_session.h).
  HttpReply building_feed(const HttpRequest& request, const std::string& building, bool answer_subprotocol,
                          const HttpPeer& peer);
  HttpResponse readiness() const;
  HttpResponse building_map(const std::string& building);
  HttpResponse building_robots(const std::string& building) const;
  bool has_map(const std::string& building) const;

  ServerContext& context_;
  std::function<bool()> draining_;
  const WebFiles web_;
};

}  // namespace vlp::server
