#include "server/position_json.h"

namespace vlp::server {
using nlohmann::json;

json answer_counts_json(const RobotAnswerCounts& counts) {
  const std::uint64_t answered = counts.answered();
  return {{"frames_answered", answered},
          {"vlp_fixes", counts.vlp_fixes},
          {"odometry_fixes", counts.odometry_fixes},
          {"no_fixes", counts.no_fixes},
          // VLP fixes per frame answered; null before the first answer.
          {"fix_rate", answered == 0 ? json(nullptr)
                                     : json(static_cast<double>(counts.vlp_fixes) / static_cast<double>(answered))}};
}

const char* fix_source_name(FixSource source) { return source == FixSource::kVlp ? "vlp" : "odometry"; }

json position_fields_json(const LatestPosition& p) {
  json covariance = json::array();
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) covariance.push_back(p.fix.covariance(r, c));
  }
  return {{"t_ns", p.t_ns},
          {"answered_unix_ns", p.answered_unix_ns},
          {"source", fix_source_name(p.fix.source)},
          {"pose", {{"x_m", p.fix.pose.x_m}, {"y_m", p.fix.pose.y_m}, {"z_m", p.fix.pose.z_m},
                    {"yaw_rad", p.fix.pose.yaw_rad}}},
          {"covariance", std::move(covariance)},
          {"led_ids", p.fix.led_ids},
          {"map_version", p.map_version}};
}

json robot_entry_json(const RobotSnapshot& r, std::int64_t now_unix_ns) {
  json position = nullptr;
  if (r.latest) {
    position = position_fields_json(*r.latest);
    position["age_s"] = static_cast<double>(now_unix_ns - r.latest->answered_unix_ns) * 1e-9;
  }
  json entry = {{"robot_id", r.robot_id},
                {"session_id", std::to_string(r.session_id)},
                {"session_open", r.session_open},
                {"connected_unix_ns", r.connected_unix_ns},
                {"position", std::move(position)}};
  entry.update(answer_counts_json(r.counts));
  return entry;
}

std::string dump_json(const json& document) { return document.dump(-1, ' ', false, json::error_handler_t::replace); }

}  // namespace vlp::server
