#include <string>

#include <gtest/gtest.h>

#include <vlp/client.h>

#include "sdk/src/network_link.h"

namespace vlp::sdk {
namespace {

ClientConfig valid_config() {
  ClientConfig config;
  config.endpoints = {"127.0.0.1:7400"};
  config.tls.plaintext = true;
  config.robot_id = "r1";
  config.building = "lab-a";
  config.camera = {640, 480, 600.0, 600.0, 319.5, 239.5, {}, 2e-5, 5e-5};
  return config;
}

TEST(ClientConfig, ValidConfigPasses) {
  std::string why;
  EXPECT_EQ(validate(valid_config(), &why), Result::kOk) << why;
}

TEST(ClientConfig, EachBadFieldIsNamed) {
  struct Case {
    const char* field;
    void (*spoil)(ClientConfig&);
    Result expected;
  };
  const Case cases[] = {
      {"endpoints", [](ClientConfig& c) { c.endpoints.clear(); }, Result::kInvalidArgument},
      {"endpoints", [](ClientConfig& c) { c.endpoints = {"no-port"}; }, Result::kInvalidArgument},
      {"robot_id", [](ClientConfig& c) { c.robot_id.clear(); }, Result::kInvalidArgument},
      {"building", [](ClientConfig& c) { c.building.clear(); }, Result::kInvalidArgument},
      {"camera", [](ClientConfig& c) { c.camera.fx_px = -1.0; }, Result::kInvalidCamera},
      {"mount", [](ClientConfig& c) { c.mount.rotation[0] = 2.0; }, Result::kInvalidArgument},
      {"max_queued_frames", [](ClientConfig& c) { c.max_queued_frames = 0; }, Result::kInvalidArgument},
      {"max_queued_frames", [](ClientConfig& c) { c.max_queued_frames = kMaxQueuedFramesLimit + 1; },
       Result::kInvalidArgument},
      {"max_buffered_samples", [](ClientConfig& c) { c.max_buffered_samples = kMaxBufferedSamplesLimit + 1; },
       Result::kInvalidArgument},
      {"sample_hold", [](ClientConfig& c) { c.sample_hold = std::chrono::milliseconds(-1); }, Result::kInvalidArgument},
      {"sample_hold", [](ClientConfig& c) { c.sample_hold = kMaxSampleHoldLimit + std::chrono::milliseconds(1); },
       Result::kInvalidArgument},
      {"reconnect_backoff", [](ClientConfig& c) { c.reconnect_backoff_max = std::chrono::milliseconds(1); },
       Result::kInvalidArgument},
      {"roi.decimation", [](ClientConfig& c) { c.roi.decimation = 0; }, Result::kInvalidArgument},
      {"roi.png_compression_level", [](ClientConfig& c) { c.roi.png_compression_level = 10; },
       Result::kInvalidArgument},
      {"roi.zstd_compression_level", [](ClientConfig& c) { c.roi.zstd_compression_level = 0; },
       Result::kInvalidArgument},
      {"roi.zstd_compression_level", [](ClientConfig& c) { c.roi.zstd_compression_level = 20; },
       Result::kInvalidArgument},
      {"roi.crop_encoding", [](ClientConfig& c) { c.roi.crop_encoding = static_cast<CropEncoding>(7); },
       Result::kInvalidArgument},
  };
  for (const Case& c : cases) {
    ClientConfig config = valid_config();
    c.spoil(config);
    std::string why;
    EXPECT_EQ(validate(config, &why), c.expected) << c.field;
    EXPECT_NE(why.find(c.field), std::string::npos) << why;
  }
}

TEST(ClientConfig, StartRefusesABadConfigWithItsReason) {
  ClientConfig config = valid_config();
  config.building.clear();
  Client client(config);
  EXPECT_EQ(client.start(), Result::kInvalidArgument);
  EXPECT_NE(client.connection_status().message.find("building"), std::string::npos);
}

TEST(ClientConfig, SendingBeforeStartIsNotConnected) {
  Client client(valid_config());
  EXPECT_EQ(client.send_yaw(1, 0.0, YawSource::kImu), Result::kNotConnected);
  EXPECT_EQ(client.wait_connected(std::chrono::milliseconds(0)), Result::kNotConnected);
}

TEST(Endpoint, ParsesHostPortAndBracketedV6) {
  auto a = internal::parse_endpoint("example.org:7400");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->host, "example.org");
  EXPECT_EQ(a->port, "7400");
  auto b = internal::parse_endpoint("[::1]:80");
  ASSERT_TRUE(b);
  EXPECT_EQ(b->host, "::1");
  EXPECT_FALSE(internal::parse_endpoint("::1:80"));
  EXPECT_FALSE(internal::parse_endpoint("host:"));
  EXPECT_FALSE(internal::parse_endpoint("host:99999"));
  EXPECT_FALSE(internal::parse_endpoint("host:0"));
  EXPECT_FALSE(internal::parse_endpoint("host:7x"));
}

TEST(ClientConfig, CropEncodingsHaveNames) {
  EXPECT_STREQ(to_string(CropEncoding::kPng), "png");
  EXPECT_STREQ(to_string(CropEncoding::kGray8SubZstd), "gray8_sub_zstd");
  EXPECT_STREQ(to_string(static_cast<CropEncoding>(7)), "?");
}

}  // namespace
}  // namespace vlp::sdk
