// check_hello's reading of Hello.learning: what a positioning session does
// with the robot's stored self-calibration (docs/server.md).
#include <variant>

#include <gtest/gtest.h>

#include "proto/conversions.h"
#include "proto/framing.h"
#include "server/handshake.h"

namespace vlp::server {
namespace {

v1::Hello valid_hello(v1::LearningUse learning) {
  CameraModel camera;
  camera.width_px = 1280;
  camera.height_px = 1024;
  camera.fx_px = camera.fy_px = 1000.0;
  camera.cx_px = 639.5;
  camera.cy_px = 511.5;
  camera.line_time_s = 2.0e-5;
  camera.exposure_s = 5.0e-5;
  v1::Hello hello;
  hello.set_protocol_version(proto::kProtocolVersion);
  hello.set_robot_id("amr-1");
  hello.set_building("lab");
  *hello.mutable_camera() = proto::ToProto(camera);
  *hello.mutable_mount() = proto::ToProto(Mount{});
  hello.set_learning(learning);
  return hello;
}

AcceptedHello accepted(v1::LearningUse learning) {
  auto checked = check_hello(valid_hello(learning), SyncPolicy::kInterpolate);
  const auto* refusal = std::get_if<Refusal>(&checked);
  EXPECT_EQ(refusal, nullptr) << (refusal ? refusal->message : "");
  return refusal ? AcceptedHello{} : std::get<AcceptedHello>(checked);
}

TEST(HelloLearning, UnspecifiedAndContinueLoadAndStore) {
  for (v1::LearningUse use : {v1::LEARNING_USE_UNSPECIFIED, v1::LEARNING_USE_CONTINUE}) {
    const AcceptedHello a = accepted(use);
    EXPECT_TRUE(a.load_learning) << use;
    EXPECT_TRUE(a.store_learning) << use;
  }
}

TEST(HelloLearning, FreshStartsFromZeroAndStores) {
  const AcceptedHello a = accepted(v1::LEARNING_USE_FRESH);
  EXPECT_FALSE(a.load_learning);
  EXPECT_TRUE(a.store_learning);
}

TEST(HelloLearning, EphemeralNeitherLoadsNorStores) {
  const AcceptedHello a = accepted(v1::LEARNING_USE_EPHEMERAL);
  EXPECT_FALSE(a.load_learning);
  EXPECT_FALSE(a.store_learning);
}

TEST(HelloLearning, AnUnknownValueIsRefusedByName) {
  auto checked = check_hello(valid_hello(static_cast<v1::LearningUse>(9)), SyncPolicy::kInterpolate);
  const auto* refusal = std::get_if<Refusal>(&checked);
  ASSERT_NE(refusal, nullptr);
  EXPECT_EQ(refusal->code, v1::RESULT_CODE_INVALID_VALUE);
  EXPECT_NE(refusal->message.find("Hello.learning 9 is unknown"), std::string::npos) << refusal->message;
}

}  // namespace
}  // namespace vlp::server
