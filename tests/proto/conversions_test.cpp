#include "proto/conversions.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace vlp::proto {
namespace {

using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

CameraModel test_camera() {
  CameraModel c;
  c.width_px = 2048;
  c.height_px = 1536;
  c.fx_px = 2196.0;
  c.fy_px = 2190.5;
  c.cx_px = 1023.5;
  c.cy_px = 767.5;
  c.distortion = {-0.1, 0.02, 0.001, -0.002, 0.003};
  c.line_time_s = 2.0e-5;
  c.exposure_s = 5.0e-5;
  return c;
}

Mount test_mount() {
  Mount m;
  const double a = 0.3;
  m.rotation << std::cos(a), -std::sin(a), 0.0, std::sin(a), std::cos(a), 0.0, 0.0, 0.0, 1.0;
  m.translation_m = Eigen::Vector3d(0.05, -0.01, 0.2);
  return m;
}

LedMap test_map() {
  LedMap map;
  map.building = "lab-a";
  map.leds.push_back(Led{7, 1565.4, Eigen::Vector3d(1.2, 1.35, 2.73), 0.15});
  map.leds.push_back(Led{3, 2500.0, Eigen::Vector3d(-4.0, 0.5, 2.8), 0.1});
  map.leds.push_back(Led{11, 1565.4, Eigen::Vector3d(40.0, 30.0, 3.0), 0.2});  // reused far away
  return map;
}

// ---- camera ---------------------------------------------------------------

TEST(CameraConversion, RoundTripKeepsEveryField) {
  const CameraModel in = test_camera();
  const v1::CameraModel wire = ToProto(in);
  EXPECT_EQ(wire.distortion_size(), 5);
  EXPECT_EQ(wire.distortion(4), 0.003);
  Expected<CameraModel> out = FromProto(wire);
  ASSERT_TRUE(out.ok()) << out.error().message;
  EXPECT_EQ(out->width_px, in.width_px);
  EXPECT_EQ(out->height_px, in.height_px);
  EXPECT_EQ(out->fx_px, in.fx_px);
  EXPECT_EQ(out->fy_px, in.fy_px);
  EXPECT_EQ(out->cx_px, in.cx_px);
  EXPECT_EQ(out->cy_px, in.cy_px);
  EXPECT_EQ(out->distortion, in.distortion);
  EXPECT_EQ(out->line_time_s, in.line_time_s);
  EXPECT_EQ(out->exposure_s, in.exposure_s);
}

TEST(CameraConversion, RefusesWrongDistortionCount) {
  for (int count : {0, 4, 6}) {
    v1::CameraModel wire = ToProto(test_camera());
    wire.clear_distortion();
    for (int i = 0; i < count; ++i) wire.add_distortion(0.0);
    Expected<CameraModel> out = FromProto(wire);
    ASSERT_FALSE(out.ok()) << count;
    EXPECT_EQ(out.error().code, ErrorCode::kInvalidArgument);
    EXPECT_THAT(out.error().message, HasSubstr("CameraModel.distortion has " + std::to_string(count)));
  }
}

TEST(CameraConversion, RefusesSizesBeyondLimitsBeforeNarrowing) {
  v1::CameraModel wire = ToProto(test_camera());
  wire.set_width_px(0xFFFFFFFFu);  // would wrap to -1 as an int
  Expected<CameraModel> out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("CameraModel.width_px 4294967295"));

  wire = ToProto(test_camera());
  wire.set_height_px(0);
  out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("CameraModel.height_px 0"));
}

TEST(CameraConversion, RefusesNonFiniteAndInvalidValuesThroughCoreValidation) {
  v1::CameraModel wire = ToProto(test_camera());
  wire.set_fx_px(kNaN);
  Expected<CameraModel> out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("CameraModel: camera fx"));

  wire = ToProto(test_camera());
  wire.set_distortion(2, kInf);
  out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("p1"));

  wire = ToProto(test_camera());
  wire.set_line_time_s(0.0);
  EXPECT_FALSE(FromProto(wire).ok());
}

TEST(CameraConversion, NegativeCoreSizeIsSentAsZeroAndRefused) {
  CameraModel bad = test_camera();
  bad.width_px = -5;
  EXPECT_EQ(ToProto(bad).width_px(), 0u);
  EXPECT_FALSE(FromProto(ToProto(bad)).ok());
}

// ---- mount ----------------------------------------------------------------

TEST(MountConversion, RoundTripIsRowMajor) {
  const Mount in = test_mount();
  const v1::Mount wire = ToProto(in);
  ASSERT_EQ(wire.rotation_size(), 9);
  EXPECT_EQ(wire.rotation(1), in.rotation(0, 1));  // row-major: (0,1) second
  EXPECT_EQ(wire.rotation(3), in.rotation(1, 0));
  Expected<Mount> out = FromProto(wire);
  ASSERT_TRUE(out.ok()) << out.error().message;
  EXPECT_EQ(out->rotation, in.rotation);
  EXPECT_EQ(out->translation_m, in.translation_m);
}

TEST(MountConversion, RefusesWrongCounts) {
  v1::Mount wire = ToProto(test_mount());
  wire.mutable_rotation()->RemoveLast();
  Expected<Mount> out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("Mount.rotation has 8 values, expected 9"));

  wire = ToProto(test_mount());
  wire.add_translation_m(1.0);
  out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("Mount.translation_m has 4 values, expected 3"));
}

TEST(MountConversion, RefusesNonFiniteNamingTheElement) {
  v1::Mount wire = ToProto(test_mount());
  wire.set_rotation(5, kNaN);
  Expected<Mount> out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("Mount.rotation[5]"));

  wire = ToProto(test_mount());
  wire.set_translation_m(2, -kInf);
  out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("Mount.translation_m[2]"));
}

TEST(MountConversion, RefusesANonRotation) {
  v1::Mount wire = ToProto(Mount{});
  wire.set_rotation(0, -1.0);  // a reflection
  Expected<Mount> out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("Mount: mount rotation determinant"));
}

// ---- LEDs and maps --------------------------------------------------------

TEST(MapConversion, RoundTripKeepsOrderAndValuesAndSetsVersion) {
  const LedMap in = test_map();
  const v1::LedMap wire = ToProto(in, 42);
  EXPECT_EQ(wire.version(), 42u);
  EXPECT_EQ(wire.building(), "lab-a");
  Expected<LedMap> out = FromProto(wire);
  ASSERT_TRUE(out.ok()) << out.error().message;
  EXPECT_EQ(out->building, in.building);
  ASSERT_EQ(out->leds.size(), in.leds.size());
  for (std::size_t i = 0; i < in.leds.size(); ++i) {
    EXPECT_EQ(out->leds[i].id, in.leds[i].id);
    EXPECT_EQ(out->leds[i].frequency_hz, in.leds[i].frequency_hz);
    EXPECT_EQ(out->leds[i].position_m, in.leds[i].position_m);
    EXPECT_EQ(out->leds[i].diameter_m, in.leds[i].diameter_m);
  }
}

TEST(MapConversion, RefusesEmptyAndOverlongBuilding) {
  v1::LedMap wire = ToProto(test_map());
  wire.set_building("");
  Expected<LedMap> out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("LedMap.building is empty"));

  wire.set_building(std::string(kMaxBuildingNameBytes + 1, 'b'));
  out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("257 bytes"));
}

TEST(MapConversion, RefusesNonFiniteLedNamingIndexAndId) {
  v1::LedMap wire = ToProto(test_map());
  wire.mutable_leds(1)->set_y_m(kNaN);
  Expected<LedMap> out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("LedMap.leds[1]: Led (id 3).y_m is nan"));
}

TEST(MapConversion, RefusesDuplicateIdsThroughCoreValidation) {
  v1::LedMap wire = ToProto(test_map());
  wire.mutable_leds(2)->set_id(7);
  Expected<LedMap> out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().code, ErrorCode::kInvalidArgument);
  EXPECT_THAT(out.error().message, HasSubstr("LED id 7"));
}

TEST(MapConversion, RefusesCloseFrequenciesInOneView) {
  v1::LedMap wire = ToProto(test_map());
  wire.mutable_leds(1)->set_frequency_hz(1570.0);  // 4.6 Hz from LED 7, 5 m away
  EXPECT_FALSE(FromProto(wire).ok());
  // With a looser decoder option the same map passes.
  MapValidationOptions loose;
  loose.min_frequency_separation_hz = 1.0;
  EXPECT_TRUE(FromProto(wire, loose).ok());
}

TEST(MapConversion, RefusesEmptyMapAndTooManyLedsBeforeCopying) {
  v1::LedMap wire;
  wire.set_building("x");
  EXPECT_FALSE(FromProto(wire).ok());
  for (std::size_t i = 0; i <= kMaxLedsPerMap; ++i) wire.add_leds();
  Expected<LedMap> out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().code, ErrorCode::kLimitExceeded);
}

// ---- sync policy and position source --------------------------------------

TEST(SyncPolicyConversion, RoundTripAndDefault) {
  for (SyncPolicy p : {SyncPolicy::kFilter, SyncPolicy::kLatest, SyncPolicy::kInterpolate}) {
    Expected<SyncPolicy> back = FromProto(ToProto(p));
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(*back, p);
  }
  Expected<SyncPolicy> unspecified = FromProto(v1::SYNC_POLICY_UNSPECIFIED);
  ASSERT_TRUE(unspecified.ok());
  EXPECT_EQ(*unspecified, SyncPolicy::kInterpolate);
}

TEST(SyncPolicyConversion, RefusesUnknownNumber) {
  Expected<SyncPolicy> out = FromProto(static_cast<v1::SyncPolicy>(17));
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("sync_policy 17"));
}

TEST(PositionSourceConversion, RoundTripAndRefusals) {
  for (PositionSource s : {PositionSource::kVlp, PositionSource::kOdom, PositionSource::kFused}) {
    Expected<PositionSource> back = FromProto(ToProto(s));
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(*back, s);
  }
  EXPECT_FALSE(FromProto(v1::POSITION_SOURCE_UNSPECIFIED).ok());
  EXPECT_FALSE(FromProto(static_cast<v1::PositionSource>(99)).ok());
  EXPECT_STREQ(to_string(PositionSource::kOdom), "odom");
}

// ---- positions ------------------------------------------------------------

PositionPayload test_payload() {
  PositionPayload p;
  p.t_ns = 1'033'000'000;
  p.pose = Pose2{1.2031, 0.8820, 0.2011, 0.0131};
  p.covariance = Covariance6::Identity() * kUnobservedVariance;
  p.covariance(0, 0) = 1e-4;
  p.covariance(1, 1) = 2e-4;
  p.covariance(0, 1) = p.covariance(1, 0) = 3e-5;
  p.covariance(0, 5) = p.covariance(5, 0) = -1e-6;  // x-yaw: tests row-major order
  p.covariance(5, 5) = 1e-3;
  p.source = PositionSource::kOdom;
  p.led_ids = {3, 9};
  return p;
}

TEST(PositionConversion, RoundTripIsRowMajorAndLeavesSessionFieldsAlone) {
  const PositionPayload in = test_payload();
  v1::Position wire;
  wire.set_frame_id(77);
  wire.set_map_version(5);
  ToProto(in, &wire);
  EXPECT_EQ(wire.frame_id(), 77u);
  EXPECT_EQ(wire.map_version(), 5u);
  ASSERT_EQ(wire.covariance_size(), 36);
  EXPECT_EQ(wire.covariance(5), -1e-6);       // row 0, column 5
  EXPECT_EQ(wire.covariance(1), 3e-5);        // row 0, column 1
  EXPECT_EQ(wire.source(), v1::POSITION_SOURCE_ODOM);

  Expected<PositionPayload> out = FromProto(wire);
  ASSERT_TRUE(out.ok()) << out.error().message;
  EXPECT_EQ(out->t_ns, in.t_ns);
  EXPECT_EQ(out->pose.x_m, in.pose.x_m);
  EXPECT_EQ(out->pose.y_m, in.pose.y_m);
  EXPECT_EQ(out->pose.z_m, in.pose.z_m);
  EXPECT_EQ(out->pose.yaw_rad, in.pose.yaw_rad);
  EXPECT_EQ(out->covariance, in.covariance);
  EXPECT_EQ(out->source, in.source);
  EXPECT_EQ(out->led_ids, in.led_ids);
}

TEST(PositionConversion, ToProtoReplacesRepeatedFields) {
  v1::Position wire;
  ToProto(test_payload(), &wire);
  ToProto(test_payload(), &wire);  // a reused message must not grow
  EXPECT_EQ(wire.covariance_size(), 36);
  EXPECT_EQ(wire.led_ids_size(), 2);
}

TEST(PositionConversion, RefusesBadCovariance) {
  v1::Position wire;
  ToProto(test_payload(), &wire);
  wire.mutable_covariance()->RemoveLast();
  Expected<PositionPayload> out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("Position.covariance has 35 values, expected 36"));

  ToProto(test_payload(), &wire);
  wire.set_covariance(14, kNaN);
  out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("Position.covariance[14]"));

  ToProto(test_payload(), &wire);
  wire.set_covariance(7, -1.0);  // variance of y
  out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("negative"));

  ToProto(test_payload(), &wire);
  wire.set_covariance(1, 0.5);  // (0,1) no longer equals (1,0)
  out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("not symmetric"));
}

TEST(PositionConversion, RefusesNonFinitePoseUnknownSourceAndTooManyIds) {
  v1::Position wire;
  ToProto(test_payload(), &wire);
  wire.set_yaw_rad(kNaN);
  Expected<PositionPayload> out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error().message, HasSubstr("Position.yaw_rad"));

  ToProto(test_payload(), &wire);
  wire.set_source(v1::POSITION_SOURCE_UNSPECIFIED);
  EXPECT_FALSE(FromProto(wire).ok());

  ToProto(test_payload(), &wire);
  for (int i = 0; i < kMaxLedIdsPerPosition; ++i) wire.add_led_ids(static_cast<std::uint32_t>(i));
  out = FromProto(wire);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().code, ErrorCode::kLimitExceeded);
}

// ---- bytes ----------------------------------------------------------------

TEST(Serialize, RoundTripThroughParse) {
  v1::Hello hello;
  hello.set_protocol_version(1);
  hello.set_robot_id("r1");
  *hello.mutable_camera() = ToProto(test_camera());
  Expected<std::string> bytes = serialize(hello);
  ASSERT_TRUE(bytes.ok());
  const std::span<const std::uint8_t> view(reinterpret_cast<const std::uint8_t*>(bytes->data()), bytes->size());
  Expected<v1::Hello> back = parse<v1::Hello>(view);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->robot_id(), "r1");
  EXPECT_EQ(back->camera().fx_px(), 2196.0);
}

TEST(Serialize, RefusesMessageOverTheLimit) {
  v1::Error error;
  error.set_message(std::string(200, 'x'));
  Expected<std::string> bytes = serialize(error, 100);
  ASSERT_FALSE(bytes.ok());
  EXPECT_EQ(bytes.error().code, ErrorCode::kLimitExceeded);
  EXPECT_THAT(bytes.error().message, HasSubstr("vlp.v1.Error"));
  EXPECT_TRUE(serialize(error, 1000).ok());
}

TEST(Parse, ReportsMalformedNamingTheType) {
  // Field 1 as a length-delimited string that claims 100 bytes and has 2.
  const std::vector<std::uint8_t> garbage = {0x0A, 0x64, 0x41, 0x42};
  Expected<v1::AdminRequest> out = parse<v1::AdminRequest>(garbage);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().code, ErrorCode::kParseError);
  EXPECT_THAT(out.error().message, HasSubstr("malformed vlp.v1.AdminRequest body (4 bytes)"));
}

TEST(Parse, EmptyBodyIsADefaultMessage) {
  Expected<v1::Ping> out = parse<v1::Ping>({});
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->nonce(), 0u);
}

}  // namespace
}  // namespace vlp::proto
