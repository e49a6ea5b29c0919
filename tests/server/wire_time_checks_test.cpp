// Robot time stamps outside (0, 2^62) ns are refused at the session's edge
// with INVALID_VALUE, naming the stamp (server/sensor_checks.h), before the
// order check and before anything reaches the pipeline.
#include <limits>

#include <gtest/gtest.h>

#include "server/sensor_checks.h"
#include "server/survey_checks.h"

namespace vlp::server {
namespace {

constexpr TimeNs kMax = std::numeric_limits<TimeNs>::max();

CameraModel camera() {
  CameraModel c;
  c.width_px = 640;
  c.height_px = 480;
  return c;
}

void expect_refused(const std::optional<Refusal>& r, TimeNs t_ns) {
  ASSERT_TRUE(r) << "t_ns " << t_ns << " was accepted";
  EXPECT_EQ(r->code, v1::RESULT_CODE_INVALID_VALUE);
  EXPECT_FALSE(r->fatal);
  EXPECT_NE(r->message.find(std::to_string(t_ns)), std::string::npos) << r->message;
}

TEST(WireTimeChecks, StampsOutsideTheRangeAreInvalidValues) {
  EXPECT_FALSE(check_wire_time("Yaw", kMinWireTimeNs));
  EXPECT_FALSE(check_wire_time("Yaw", kMaxWireTimeNs));
  for (TimeNs bad : {TimeNs{0}, TimeNs{-1}, kMaxWireTimeNs + 1, kMax, std::numeric_limits<TimeNs>::min()}) {
    SensorStreamChecks checks(camera(), SessionLimits{});
    v1::Yaw yaw;
    yaw.set_t_ns(bad);
    expect_refused(checks.check_yaw(yaw), bad);
    v1::Odometry odometry;
    odometry.set_t_ns(bad);
    expect_refused(checks.check_odometry(odometry), bad);
    v1::Frame frame;
    frame.set_frame_id(7);
    frame.set_t_ns(bad);
    frame.set_sensor_width_px(640);
    frame.set_sensor_height_px(480);
    const auto r = checks.check_frame(frame);
    expect_refused(r, bad);
    EXPECT_EQ(r->frame_id, 7u);
    v1::SlamPose pose;
    pose.set_t_ns(bad);
    expect_refused(check_slam_pose(pose), bad);
  }
}

TEST(WireTimeChecks, ARefusedStampDoesNotAdvanceTheStream) {
  SensorStreamChecks checks(camera(), SessionLimits{});
  v1::Yaw yaw;
  yaw.set_t_ns(kMax);
  EXPECT_TRUE(checks.check_yaw(yaw));
  yaw.set_t_ns(1'000'000'000);
  EXPECT_FALSE(checks.check_yaw(yaw)) << "the refused stamp must not count as the stream's newest";
}

}  // namespace
}  // namespace vlp::server
