#pragma once
// The session's edge, outbound: a pipeline's answers (server/pipeline_answers.h)
// -> wire messages, encoded on the calling worker thread and handed to the
// session's ReplySink, with the server's metrics counted on the way.
//
// A positioning session's answers are also noted for the HTTP side on the
// way out (AnswerTaps): the robot's latest position and counts
// (robot_board.h), its building's counters (building_counters.h) and the
// live feed (position_feed.h) and MQTT (mqtt_publisher.h), with the same
// answered_unix_ns.
//
// Thread safety: every member is safe from any thread (encoding is pure,
// ReplySink::deliver, the metrics and the taps are thread-safe).

#include <memory>

#include "server/building_counters.h"
#include "server/metrics.h"
#include "server/mqtt_publisher.h"
#include "server/pipeline_answers.h"
#include "server/position_feed.h"
#include "server/reply_sink.h"
#include "server/robot_board.h"

namespace vlp::server {

// Where else a session's answers are noted; all null for survey sessions.
struct AnswerTaps {
  std::shared_ptr<RobotTrack> robot;
  std::shared_ptr<BuildingAnswerCounts> building;
  // The live feed (rate-limited there): who the positions are of.
  PositionFeed* feed = nullptr;
  FeedRobot feed_robot;
  // MQTT (rate-limited and queued there); null unless mqtt.enabled.
  MqttPublisher* mqtt = nullptr;
};

class WireAnswers final : public AnswerSink {
 public:
  WireAnswers(std::weak_ptr<ReplySink> sink, Metrics& metrics, AnswerTaps taps = {})
      : sink_(std::move(sink)), metrics_(metrics), taps_(std::move(taps)) {}

  void position(const PositionAnswer& answer) override;
  void no_fix(const NoFixAnswer& answer) override;
  void refuse(const InputRefusal& refusal) override;

 private:
  void send(std::vector<std::uint8_t> encoded);

  std::weak_ptr<ReplySink> sink_;
  Metrics& metrics_;
  AnswerTaps taps_;
};

}  // namespace vlp::server
