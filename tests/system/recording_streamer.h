#pragma once
// A recording's frame groups streamed by a raw robot (raw_robot.h) with
// their yaw, looped with the time shifted by a loop's length each time
// round, so that a robot can stream for as long as a test needs.

#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include "recording/recording_reader.h"
#include "tests/system/raw_robot.h"
#include "tests/system/simulated_run.h"
#include "vlp/v1/robot.pb.h"

namespace vlp::testing {

class RecordingStreamer {
 public:
  explicit RecordingStreamer(const Recording& rec) : rec_(rec) {
    for (std::size_t i = 0; i < rec.frames.size(); ++i) {
      if (i == 0 || rec.frames[i].t_ns != rec.frames[i - 1].t_ns) starts_.push_back(i);
    }
  }

  // Sends one frame with its yaw and waits for its answer (a Position or a
  // NoFix); the round trip, nullopt if the connection failed.
  std::optional<std::chrono::steady_clock::duration> stream_one(RawRobot& robot) {
    if (k_ == starts_.size()) {
      k_ = 0;
      next_yaw_ = 0;
      offset_ns_ += rec_.frames.back().t_ns - rec_.frames.front().t_ns + 33'000'000;
    }
    const std::size_t index = starts_[k_++];
    const TimeNs t_ns = rec_.frames[index].t_ns;
    while (next_yaw_ < rec_.yaw.size() && rec_.yaw[next_yaw_].t_ns <= t_ns + 100'000'000) {
      v1::Yaw y;
      y.set_t_ns(rec_.yaw[next_yaw_].t_ns + offset_ns_);
      y.set_yaw_rad(rec_.yaw[next_yaw_].yaw_rad);
      y.set_source(v1::YAW_SOURCE_IMU);
      robot.send(proto::MessageType::kYaw, y);
      ++next_yaw_;
    }
    v1::Frame f;
    f.set_frame_id(++id_);
    f.set_t_ns(t_ns + offset_ns_);
    f.set_sensor_width_px(static_cast<std::uint32_t>(rec_.meta.camera.width_px));
    f.set_sensor_height_px(static_cast<std::uint32_t>(rec_.meta.camera.height_px));
    if (!add_recording_crops(rec_, index, f)) return std::nullopt;
    const auto sent = std::chrono::steady_clock::now();
    if (!robot.send(proto::MessageType::kFrame, f)) return std::nullopt;
    for (;;) {
      auto r = robot.next_any();
      if (!r) return std::nullopt;
      if (r->type == proto::MessageType::kPosition || r->type == proto::MessageType::kNoFix) {
        return std::chrono::steady_clock::now() - sent;
      }
    }
  }

 private:
  const Recording& rec_;
  std::vector<std::size_t> starts_;
  std::size_t k_ = 0;
  std::size_t next_yaw_ = 0;
  TimeNs offset_ns_ = 0;
  std::uint64_t id_ = 0;
};

}  // namespace vlp::testing
