#pragma once
// Counters an operator scrapes (Prometheus text format, GET /metrics:
// http_service.h) and
// the admin Stats reply reads. Everything is a relaxed atomic: sessions on
// the I/O thread and robot pipelines on the worker pool bump them without a
// lock, and a scrape sees each counter's latest value (not one consistent
// snapshot across counters, which Prometheus does not expect anyway).
//
// Thread safety: all members are safe to call concurrently.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace vlp::server {

// Upper bounds (seconds) of the latency histogram's buckets: 0.25 ms .. 1 s.
inline constexpr std::array<double, 14> kLatencyBucketsS = {
    0.00025, 0.0005, 0.001, 0.002, 0.003, 0.005, 0.0075, 0.010, 0.015, 0.020, 0.050, 0.100, 0.250, 1.0};

// Label spaces: indices are the wire enum values (common.proto, robot.proto).
inline constexpr std::size_t kResultCodeCount = 31;
inline constexpr std::size_t kNoFixReasonCount = 10;
inline constexpr std::size_t kPositionSourceCount = 4;
// vlp_http_requests_total{code}: the statuses the HTTP side answers with
// (docs/server.md "HTTP"); anything else counts as "other".
inline constexpr std::array<unsigned, 15> kHttpStatusesCounted = {101, 200, 400, 401, 403, 404, 405, 413,
                                                                  426, 429, 431, 500, 503, 504, 505};
// vlp_feed_subscribers_dropped_total{reason}: index = FeedDropReason (position_feed.h).
inline constexpr std::array<const char*, 3> kFeedDropReasonLabels = {"slow", "timeout", "client_message"};

// vlp_mqtt_dropped_total{reason}: index = MqttDropReason (mqtt_outbox.h).
inline constexpr std::array<const char*, 3> kMqttDropReasonLabels = {"queue_full", "disconnected", "publish_error"};

// The MQTT publisher's (mqtt_publisher.h). Shared with its thread, which
// may outlive the server by a connect it cannot cut short.
struct MqttCounters {
  std::atomic<std::uint64_t> connected{0};  // a gauge: 1 while the broker accepted the connection
  std::atomic<std::uint64_t> published{0};  // handed to the connection
  std::atomic<std::uint64_t> connects{0};   // connections the broker accepted
  std::atomic<std::uint64_t> connect_failures{0};  // attempts that failed or were refused
  std::array<std::atomic<std::uint64_t>, kMqttDropReasonLabels.size()> dropped_by_reason{};
};

class LatencyHistogram {
 public:
  void observe(std::chrono::nanoseconds latency);
  // Approximate quantile (0..1) in seconds, interpolated within its bucket;
  // 0 when nothing was observed.
  double quantile_s(double q) const;
  std::uint64_t count() const { return count_.load(std::memory_order_relaxed); }
  // Appends the histogram in Prometheus text format under `name`.
  void render(const std::string& name, const std::string& help, std::string& out) const;

 private:
  std::array<std::atomic<std::uint64_t>, kLatencyBucketsS.size() + 1> buckets_{};  // last: +Inf
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::uint64_t> sum_ns_{0};
};

struct Metrics {
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();

  std::atomic<std::uint64_t> connections_open{0};
  std::atomic<std::uint64_t> connections_total{0};
  std::atomic<std::uint64_t> connections_rejected{0};  // over max_connections
  std::atomic<std::uint64_t> tls_handshake_failures{0};  // garbage, plain TCP, a refused certificate, the deadline
  std::atomic<std::uint64_t> robot_sessions_open{0};
  std::atomic<std::uint64_t> frames_received{0};
  std::atomic<std::uint64_t> frames_answered{0};  // Position or NoFix sent
  std::atomic<std::uint64_t> frames_dropped{0};   // evicted from frames in flight
  std::atomic<std::uint64_t> frames_refused{0};   // invalid frame, answered with Error
  std::atomic<std::uint64_t> yaw_samples{0};
  std::atomic<std::uint64_t> odometry_samples{0};
  std::atomic<std::uint64_t> sensor_samples_dropped{0};
  std::atomic<std::uint64_t> sample_backlog_pauses{0};
  // Reconnects (server/robot_continuity.h).
  std::atomic<std::uint64_t> robot_sessions_continued{0};  // a new connection continued a pipeline
  std::atomic<std::uint64_t> robot_sessions_replaced{0};   // ... of a session that still looked alive
  std::atomic<std::uint64_t> robot_pipelines_parked{0};    // a gauge: waiting for their robot
  std::atomic<std::uint64_t> resent_inputs_skipped{0};     // resent frames and samples already used
  std::atomic<std::uint64_t> admin_requests{0};
  std::atomic<std::uint64_t> map_updates{0};
  // Survey sessions (server/survey_*.h).
  std::atomic<std::uint64_t> surveys_open{0};
  std::atomic<std::uint64_t> survey_frames{0};      // decoded and added to a survey
  std::atomic<std::uint64_t> survey_detections{0};  // lights those frames held
  std::atomic<std::uint64_t> slam_poses{0};         // added to a survey
  std::atomic<std::uint64_t> survey_memory_bytes{0};  // held by all surveys (survey_budget.h), a gauge
  std::atomic<std::uint64_t> surveys_restored{0};     // resumed from their checkpoints at start-up
  std::atomic<std::uint64_t> surveys_expired{0};      // closed after survey_idle_timeout_s without input
  std::atomic<std::uint64_t> survey_checkpoint_flushes{0};
  std::atomic<std::uint64_t> survey_checkpoint_failures{0};  // flushes the store refused
  std::array<std::atomic<std::uint64_t>, kPositionSourceCount> positions_by_source{};
  std::array<std::atomic<std::uint64_t>, kNoFixReasonCount> no_fix_by_reason{};
  // Errors the server sent, by ResultCode.
  std::array<std::atomic<std::uint64_t>, kResultCodeCount> errors_by_code{};
  // Frame received (body complete) to answer queued for writing.
  LatencyHistogram frame_latency;
  // The HTTP side: every response by status (last: any other status).
  std::array<std::atomic<std::uint64_t>, kHttpStatusesCounted.size() + 1> http_responses_by_code{};
  // The live feed (position_feed.h, feed_session.h).
  std::atomic<std::uint64_t> feed_subscribers{0};  // a gauge
  std::atomic<std::uint64_t> feed_messages{0};     // queued for subscribers
  std::array<std::atomic<std::uint64_t>, kFeedDropReasonLabels.size()> feed_dropped_by_reason{};
  // Positions to an MQTT broker (mqtt_publisher.h); 0 while it is off.
  std::shared_ptr<MqttCounters> mqtt = std::make_shared<MqttCounters>();

  void count_error(int result_code);
  void count_position(int position_source);
  void count_no_fix(int reason);
  void count_http_response(unsigned status);
  std::uint64_t positions_total() const;
  std::uint64_t no_fix_total() const;
  std::uint64_t errors_total() const;

  // The whole exposition; map_versions are (building, version) gauges.
  std::string render_prometheus(const std::vector<std::pair<std::string, std::uint64_t>>& map_versions) const;
};

}  // namespace vlp::server
