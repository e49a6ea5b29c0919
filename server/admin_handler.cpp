#include "server/admin_handler.h"

#include <chrono>

#include <spdlog/spdlog.h>

#include "proto/conversions.h"
#include "proto/result_codes.h"
#include "server/admin_permissions.h"
#include "server/credential_admin.h"
#include "server/survey_admin.h"

namespace vlp::server {
namespace {

v1::AdminReply fail(v1::AdminReply reply, v1::ResultCode code, std::string message) {
  reply.set_result(code);
  reply.set_message(std::move(message));
  return reply;
}

v1::AdminReply map_put(v1::AdminReply reply, const v1::MapPut& put, ServerContext& context) {
  Expected<LedMap> map = proto::FromProto(put.map());
  if (!map) return fail(std::move(reply), v1::RESULT_CODE_INVALID_MAP, "MapPut.map: " + map.error().message);
  Expected<MapVersionInfo> stored = store_and_publish(std::move(*map), context);
  if (!stored) {
    return fail(std::move(reply), proto::to_result_code(stored.error().code, proto::ResultContext::kMap),
                stored.error().message);
  }
  fill_map_summary(*stored, reply.mutable_map_summary());
  reply.set_result(v1::RESULT_CODE_OK);
  return reply;
}

v1::AdminReply map_get(v1::AdminReply reply, const v1::MapGet& get, ServerContext& context) {
  Expected<VersionedMap> map = context.maps.source_get(get.building());
  if (!map) {
    return fail(std::move(reply), proto::to_result_code(map.error().code, proto::ResultContext::kMap),
                map.error().message);
  }
  *reply.mutable_map() = proto::ToProto(map->map, map->version);
  reply.set_result(v1::RESULT_CODE_OK);
  return reply;
}

v1::AdminReply map_list(v1::AdminReply reply, ServerContext& context, const std::string& scope) {
  Expected<std::vector<MapVersionInfo>> maps = context.maps.source_list();
  if (!maps) {
    return fail(std::move(reply), proto::to_result_code(maps.error().code, proto::ResultContext::kMap),
                maps.error().message);
  }
  for (const MapVersionInfo& info : *maps) {
    if (!scope.empty() && info.building != scope) continue;  // a credential of one building sees only it
    fill_map_summary(info, reply.mutable_map_list()->add_maps());
  }
  reply.set_result(v1::RESULT_CODE_OK);
  return reply;
}

v1::AdminReply map_delete(v1::AdminReply reply, const v1::MapDelete& del, ServerContext& context) {
  Expected<VersionedMap> before = context.maps.source_get(del.building());
  if (!before) {
    return fail(std::move(reply), proto::to_result_code(before.error().code, proto::ResultContext::kMap),
                before.error().message);
  }
  if (Status s = context.maps.source_remove(del.building()); !s.ok()) {
    return fail(std::move(reply), proto::to_result_code(s.error().code, proto::ResultContext::kMap), s.error().message);
  }
  context.maps.unpublish(del.building());
  context.metrics.map_updates.fetch_add(1, std::memory_order_relaxed);
  spdlog::info("admin: map of '{}' (version {}) deleted", del.building(), before->version);
  v1::MapSummary* summary = reply.mutable_map_summary();
  summary->set_building(del.building());
  summary->set_version(before->version);
  summary->set_led_count(static_cast<std::uint32_t>(before->map.leds.size()));
  reply.set_result(v1::RESULT_CODE_OK);
  return reply;
}

v1::AdminReply stats(v1::AdminReply reply, ServerContext& context) {
  const Metrics& m = context.metrics;
  v1::Stats* s = reply.mutable_stats();
  s->set_connections_open(m.connections_open.load());
  s->set_connections_total(m.connections_total.load());
  s->set_frames_received(m.frames_received.load());
  s->set_positions_sent(m.positions_total());
  s->set_no_fixes_sent(m.no_fix_total());
  s->set_frames_dropped(m.frames_dropped.load());
  s->set_protocol_errors(m.errors_total());
  s->set_latency_p50_ms(m.frame_latency.quantile_s(0.5) * 1e3);
  s->set_latency_p99_ms(m.frame_latency.quantile_s(0.99) * 1e3);
  s->set_uptime_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - m.started)
                       .count());
  reply.set_result(v1::RESULT_CODE_OK);
  return reply;
}

}  // namespace

void fill_map_summary(const MapVersionInfo& info, v1::MapSummary* out) {
  out->set_building(info.building);
  out->set_version(info.version);
  out->set_led_count(info.led_count);
  out->set_updated_unix_ns(info.updated_unix_ns);
}

Expected<MapVersionInfo> store_and_publish(LedMap map, ServerContext& context) {
  Expected<MapVersionInfo> stored = context.maps.source_put(map);
  if (!stored) return stored.error();
  // Sessions of this building see the new version at their next frame.
  const std::string building = map.building;
  context.maps.publish(building, std::make_shared<const LedMap>(std::move(map)), stored->version);
  context.metrics.map_updates.fetch_add(1, std::memory_order_relaxed);
  spdlog::info("admin: map of '{}' is now version {} ({} LEDs)", building, stored->version, stored->led_count);
  return stored;
}

v1::AdminReply handle_admin_request(const v1::AdminRequest& request, ServerContext& context) {
  context.metrics.admin_requests.fetch_add(1, std::memory_order_relaxed);
  v1::AdminReply reply;
  reply.set_request_id(request.request_id());
  // Every request is authenticated on its own, so a revoked admin
  // credential is refused from its next request on.
  Authentication who = context.authenticator->identify_admin(request.credentials());
  if (auto* refusal = std::get_if<Refusal>(&who)) return fail(std::move(reply), refusal->code, refusal->message);
  const Principal& principal = std::get<Principal>(who);
  if (std::optional<Refusal> denied = check_admin_permission(principal, request)) {
    return fail(std::move(reply), denied->code, denied->message);
  }
  const std::string scope = listing_scope(principal);
  switch (request.request_case()) {
    case v1::AdminRequest::kMapPut: return map_put(std::move(reply), request.map_put(), context);
    case v1::AdminRequest::kMapGet: return map_get(std::move(reply), request.map_get(), context);
    case v1::AdminRequest::kMapList: return map_list(std::move(reply), context, scope);
    case v1::AdminRequest::kMapDelete: return map_delete(std::move(reply), request.map_delete(), context);
    case v1::AdminRequest::kSessions: {
      for (v1::SessionInfo& info : context.sessions.describe_all()) {
        if (!scope.empty() && info.building() != scope) continue;
        *reply.mutable_sessions()->add_sessions() = std::move(info);
      }
      reply.set_result(v1::RESULT_CODE_OK);
      return reply;
    }
    case v1::AdminRequest::kStats: return stats(std::move(reply), context);
    case v1::AdminRequest::kSurveyStatus:
      answer_survey_status(request.survey_status(), context, reply);
      return reply;
    case v1::AdminRequest::kSurveyFinish:
      answer_survey_finish(request.survey_finish(), principal, context, reply);
      return reply;
    case v1::AdminRequest::kSurveyDiscard:
      answer_survey_discard(request.survey_discard(), principal, context, reply);
      return reply;
    case v1::AdminRequest::kCredentialMake:
      answer_credential_make(request.credential_make(), principal.name, context, reply);
      return reply;
    case v1::AdminRequest::kCredentialList:
      answer_credential_list(context, reply);
      return reply;
    case v1::AdminRequest::kCredentialRevoke:
      answer_credential_revoke(request.credential_revoke(), principal.name, context, reply);
      return reply;
    case v1::AdminRequest::REQUEST_NOT_SET: break;
  }
  return fail(std::move(reply), v1::RESULT_CODE_INVALID_VALUE, "AdminRequest names no request");
}

}  // namespace vlp::server
