#include "server/metrics.h"

#include <algorithm>
#include <cctype>

#include "server/prometheus_text.h"
#include "vlp/v1/common.pb.h"
#include "vlp/v1/robot.pb.h"

namespace vlp::server {
namespace {

std::uint64_t load(const std::atomic<std::uint64_t>& a) { return a.load(std::memory_order_relaxed); }

void add(std::atomic<std::uint64_t>& a) { a.fetch_add(1, std::memory_order_relaxed); }

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Label values: the enum name without its prefix, lower case ("no_light").
std::string label_of(const std::string& enum_name, const std::string& prefix) {
  if (enum_name.rfind(prefix, 0) == 0) return lower(enum_name.substr(prefix.size()));
  return lower(enum_name);
}

}  // namespace

void LatencyHistogram::observe(std::chrono::nanoseconds latency) {
  const double s = std::chrono::duration<double>(latency).count();
  std::size_t i = 0;
  while (i < kLatencyBucketsS.size() && s > kLatencyBucketsS[i]) ++i;
  add(buckets_[i]);
  add(count_);
  sum_ns_.fetch_add(static_cast<std::uint64_t>(std::max<std::int64_t>(0, latency.count())),
                    std::memory_order_relaxed);
}

double LatencyHistogram::quantile_s(double q) const {
  const std::uint64_t total = count();
  if (total == 0) return 0.0;
  const double rank = std::clamp(q, 0.0, 1.0) * static_cast<double>(total);
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < buckets_.size(); ++i) {
    const std::uint64_t in_bucket = load(buckets_[i]);
    if (in_bucket > 0 && static_cast<double>(seen + in_bucket) >= rank) {
      const double lo = i == 0 ? 0.0 : kLatencyBucketsS[i - 1];
      // The +Inf bucket has no upper bound: report its lower one.
      if (i == kLatencyBucketsS.size()) return lo;
      const double hi = kLatencyBucketsS[i];
      const double within = (rank - static_cast<double>(seen)) / static_cast<double>(in_bucket);
      return lo + (hi - lo) * std::clamp(within, 0.0, 1.0);
    }
    seen += in_bucket;
  }
  return kLatencyBucketsS.back();
}

void LatencyHistogram::render(const std::string& name, const std::string& help, std::string& out) const {
  prometheus_header(out, name, "histogram", help);
  std::uint64_t cumulative = 0;
  const std::string bucket = name + "_bucket";
  for (std::size_t i = 0; i < kLatencyBucketsS.size(); ++i) {
    cumulative += load(buckets_[i]);
    prometheus_sample(out, bucket, prometheus_label("le", prometheus_double(kLatencyBucketsS[i])), cumulative);
  }
  cumulative += load(buckets_.back());
  prometheus_sample(out, bucket, prometheus_label("le", "+Inf"), cumulative);
  prometheus_sample(out, name + "_sum", "", static_cast<double>(load(sum_ns_)) * 1e-9);
  prometheus_sample(out, name + "_count", "", cumulative);
}

void Metrics::count_error(int result_code) {
  if (result_code >= 0 && static_cast<std::size_t>(result_code) < errors_by_code.size()) add(errors_by_code[result_code]);
}
void Metrics::count_position(int position_source) {
  if (position_source >= 0 && static_cast<std::size_t>(position_source) < positions_by_source.size()) {
    add(positions_by_source[position_source]);
  }
}
void Metrics::count_no_fix(int reason) {
  if (reason >= 0 && static_cast<std::size_t>(reason) < no_fix_by_reason.size()) add(no_fix_by_reason[reason]);
}

void Metrics::count_http_response(unsigned status) {
  std::size_t i = 0;
  while (i < kHttpStatusesCounted.size() && kHttpStatusesCounted[i] != status) ++i;
  add(http_responses_by_code[i]);
}

std::uint64_t Metrics::positions_total() const {
  std::uint64_t n = 0;
  for (const auto& a : positions_by_source) n += load(a);
  return n;
}
std::uint64_t Metrics::no_fix_total() const {
  std::uint64_t n = 0;
  for (const auto& a : no_fix_by_reason) n += load(a);
  return n;
}
std::uint64_t Metrics::errors_total() const {
  std::uint64_t n = 0;
  for (const auto& a : errors_by_code) n += load(a);
  return n;
}

std::string Metrics::render_prometheus(
    const std::vector<std::pair<std::string, std::uint64_t>>& map_versions) const {
  std::string out;
  out.reserve(8192);
  const auto gauge = [&](const char* name, const char* help, std::uint64_t v) {
    prometheus_header(out, name, "gauge", help);
    prometheus_sample(out, name, "", v);
  };
  const auto counter = [&](const char* name, const char* help, std::uint64_t v) {
    prometheus_header(out, name, "counter", help);
    prometheus_sample(out, name, "", v);
  };
  gauge("vlp_connections_open", "Open TCP connections (robots and admin tools).", load(connections_open));
  gauge("vlp_robot_sessions_open", "Robot sessions past the handshake.", load(robot_sessions_open));
  counter("vlp_connections_total", "Connections accepted since start.", load(connections_total));
  counter("vlp_connections_rejected_total", "Connections refused over max_connections.", load(connections_rejected));
  counter("vlp_tls_handshake_failures_total", "Connections closed before their TLS handshake finished.",
          load(tls_handshake_failures));
  counter("vlp_frames_received_total", "Frame messages received.", load(frames_received));
  counter("vlp_frames_answered_total", "Frames answered with a Position or a NoFix.", load(frames_answered));
  counter("vlp_frames_dropped_total", "Frames dropped because frames in flight were full.", load(frames_dropped));
  counter("vlp_frames_refused_total", "Frames refused as invalid (answered with an Error).", load(frames_refused));
  counter("vlp_yaw_samples_total", "Yaw samples accepted.", load(yaw_samples));
  counter("vlp_odometry_samples_total", "Odometry samples accepted.", load(odometry_samples));
  counter("vlp_sensor_samples_dropped_total", "Yaw/odometry samples dropped because a pipeline was backed up.",
          load(sensor_samples_dropped));
  counter("vlp_sample_backlog_pauses_total",
          "Times a robot's socket was not read until its pipeline caught up with its samples.",
          load(sample_backlog_pauses));
  counter("vlp_robot_sessions_continued_total",
          "Robot sessions that continued the positioning of the same robot's earlier connection.",
          load(robot_sessions_continued));
  counter("vlp_robot_sessions_replaced_total",
          "Robot sessions closed because the same robot continued on a new connection.",
          load(robot_sessions_replaced));
  gauge("vlp_robot_pipelines_parked", "Positioning kept for robots whose connection ended, waiting for them.",
        load(robot_pipelines_parked));
  counter("vlp_resent_inputs_skipped_total",
          "Frames and samples a reconnected robot resent that were already used (resent frames answered again).",
          load(resent_inputs_skipped));
  counter("vlp_admin_requests_total", "Admin requests handled.", load(admin_requests));
  counter("vlp_map_updates_total", "Map versions published to sessions.", load(map_updates));
  gauge("vlp_surveys_open", "Surveys held by the server (one per building).", load(surveys_open));
  counter("vlp_survey_frames_total", "Survey frames decoded and added to a survey.", load(survey_frames));
  counter("vlp_survey_detections_total", "Lights found in survey frames.", load(survey_detections));
  counter("vlp_slam_poses_total", "SLAM poses added to a survey.", load(slam_poses));
  gauge("vlp_survey_memory_bytes", "Bytes all surveys hold against survey_memory_budget_bytes.",
        load(survey_memory_bytes));
  counter("vlp_surveys_restored_total", "Surveys resumed from their checkpoints at start-up.", load(surveys_restored));
  counter("vlp_surveys_expired_total", "Surveys closed after survey_idle_timeout_s without input.",
          load(surveys_expired));
  counter("vlp_survey_checkpoint_flushes_total", "Survey checkpoint flushes committed.",
          load(survey_checkpoint_flushes));
  counter("vlp_survey_checkpoint_failures_total", "Survey checkpoint flushes the store refused.",
          load(survey_checkpoint_failures));

  // Every label value from the start, at 0 until it happens: a series that
  // appears only with its first event hides that first increase from rate().
  prometheus_header(out, "vlp_positions_total", "counter", "Positions sent, by source.");
  for (std::size_t i = 1; i < positions_by_source.size(); ++i) {
    const std::string source =
        label_of(v1::PositionSource_Name(static_cast<v1::PositionSource>(i)), "POSITION_SOURCE_");
    prometheus_sample(out, "vlp_positions_total", prometheus_label("source", source), load(positions_by_source[i]));
  }
  prometheus_header(out, "vlp_no_fix_total", "counter", "NoFix answers, by reason.");
  for (std::size_t i = 1; i < no_fix_by_reason.size(); ++i) {
    const std::string reason = label_of(v1::NoFixReason_Name(static_cast<v1::NoFixReason>(i)), "NO_FIX_REASON_");
    prometheus_sample(out, "vlp_no_fix_total", prometheus_label("reason", reason), load(no_fix_by_reason[i]));
  }
  prometheus_header(out, "vlp_errors_sent_total", "counter",
                    "Error messages sent (protocol and input errors), by code.");
  for (std::size_t i = 1; i < errors_by_code.size(); ++i) {
    const auto code = static_cast<v1::ResultCode>(i);
    if (code == v1::RESULT_CODE_OK || !v1::ResultCode_IsValid(static_cast<int>(i))) continue;
    prometheus_sample(out, "vlp_errors_sent_total",
                      prometheus_label("code", label_of(v1::ResultCode_Name(code), "RESULT_CODE_")),
                      load(errors_by_code[i]));
  }
  prometheus_header(out, "vlp_http_requests_total", "counter", "HTTP responses sent, by status code.");
  for (std::size_t i = 0; i < http_responses_by_code.size(); ++i) {
    const std::string code = i < kHttpStatusesCounted.size() ? std::to_string(kHttpStatusesCounted[i]) : "other";
    prometheus_sample(out, "vlp_http_requests_total", prometheus_label("code", code), load(http_responses_by_code[i]));
  }
  gauge("vlp_feed_subscribers", "Live feed WebSocket subscribers connected.", load(feed_subscribers));
  counter("vlp_feed_messages_total", "Live feed messages queued for subscribers.", load(feed_messages));
  prometheus_header(out, "vlp_feed_subscribers_dropped_total", "counter",
                    "Live feed subscribers the server closed, by reason.");
  for (std::size_t i = 0; i < feed_dropped_by_reason.size(); ++i) {
    prometheus_sample(out, "vlp_feed_subscribers_dropped_total", prometheus_label("reason", kFeedDropReasonLabels[i]),
                      load(feed_dropped_by_reason[i]));
  }
  gauge("vlp_mqtt_connected", "1 while the MQTT broker accepted the server's connection (mqtt.enabled).",
        load(mqtt->connected));
  counter("vlp_mqtt_published_total", "Positions handed to the MQTT broker's connection.", load(mqtt->published));
  counter("vlp_mqtt_connects_total", "Connections the MQTT broker accepted.", load(mqtt->connects));
  counter("vlp_mqtt_connect_failures_total", "Connection attempts to the MQTT broker that failed or were refused.",
          load(mqtt->connect_failures));
  prometheus_header(out, "vlp_mqtt_dropped_total", "counter", "Positions not published to MQTT, by reason.");
  for (std::size_t i = 0; i < mqtt->dropped_by_reason.size(); ++i) {
    prometheus_sample(out, "vlp_mqtt_dropped_total", prometheus_label("reason", kMqttDropReasonLabels[i]),
                      load(mqtt->dropped_by_reason[i]));
  }
  frame_latency.render("vlp_frame_latency_seconds", "Frame received to its answer queued.", out);
  prometheus_header(out, "vlp_map_version", "gauge", "Current map version per building.");
  for (const auto& [building, version] : map_versions) {
    prometheus_sample(out, "vlp_map_version", prometheus_label("building", building), version);
  }
  prometheus_header(out, "vlp_uptime_seconds", "gauge", "Seconds since the server started.");
  prometheus_sample(out, "vlp_uptime_seconds", "",
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  return out;
}

}  // namespace vlp::server
