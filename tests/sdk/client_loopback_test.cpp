// The client against a scripted fake server over loopback: handshake,
// answers, reconnection, a stalled server, the clock offset and recording.
// Waits poll for an outcome with a generous deadline; nothing asserts on
// how long anything took.

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <vlp/client.h>

#include "recording/recording_reader.h"
#include "tests/sdk/fake_server.h"

namespace vlp::sdk {
namespace {

using namespace std::chrono_literals;
using testing::FakeServer;
using testing::FakeServerOptions;

constexpr int kWidthPx = 640;
constexpr int kHeightPx = 480;

bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds deadline = 15s) {
  const auto end = std::chrono::steady_clock::now() + deadline;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return done();
}

ClientConfig config_for(std::uint16_t port) {
  ClientConfig config;
  config.endpoints = {"127.0.0.1:" + std::to_string(port)};
  config.tls.plaintext = true;  // the fake server speaks plain TCP
  config.robot_id = "r1";
  config.building = "lab-a";
  config.camera = {kWidthPx, kHeightPx, 600.0, 600.0, 319.5, 239.5, {}, 2e-5, 5e-5};
  config.reconnect_backoff_min = 20ms;
  config.reconnect_backoff_max = 200ms;
  config.ping_interval = 50ms;
  return config;
}

struct Crops {
  std::vector<std::vector<std::uint8_t>> pixels;
  std::vector<Crop> crops;
};

Crops make_crops(int count, int size_px, std::uint32_t seed = 1) {
  Crops out;
  std::mt19937 random(seed);
  for (int i = 0; i < count; ++i) {
    out.pixels.emplace_back(static_cast<std::size_t>(size_px * size_px));
    for (auto& p : out.pixels.back()) p = static_cast<std::uint8_t>(random());
  }
  for (int i = 0; i < count; ++i) {
    out.crops.push_back(Crop{10 + i * (size_px + 1), 20, GrayImage{out.pixels[static_cast<std::size_t>(i)].data(),
                                                                    size_px, size_px, size_px}});
  }
  return out;
}

class StateLog {
 public:
  void add(const ConnectionStatus& s) {
    std::lock_guard lock(mutex_);
    states_.push_back(s.state);
  }
  bool saw_after(ConnectionState first, ConnectionState then) const {
    std::lock_guard lock(mutex_);
    bool seen_first = false;
    for (ConnectionState s : states_) {
      if (s == first) seen_first = true;
      if (seen_first && s == then) return true;
    }
    return false;
  }
  int count(ConnectionState state) const {
    std::lock_guard lock(mutex_);
    return static_cast<int>(std::count(states_.begin(), states_.end(), state));
  }

 private:
  mutable std::mutex mutex_;
  std::vector<ConnectionState> states_;
};

TEST(ClientLoopback, CropsAreAnsweredWithAPositionForTheirFrame) {
  FakeServer server;
  ASSERT_TRUE(server.start());
  Client client(config_for(server.port()));
  std::mutex mutex;
  std::vector<Position> positions;
  Subscription sub = client.subscribe_positions([&](const Position& p) {
    std::lock_guard lock(mutex);
    positions.push_back(p);
  });
  ASSERT_EQ(client.start(), Result::kOk);
  ASSERT_EQ(client.wait_connected(15s), Result::kOk);
  EXPECT_EQ(client.connection_status().session_id, "fake-1");
  EXPECT_EQ(client.connection_status().map_version, 7u);

  ASSERT_EQ(client.send_yaw(1'000, 0.5, YawSource::kImu), Result::kOk);
  Crops crops = make_crops(2, 16);
  std::uint64_t frame_id = 0;
  ASSERT_EQ(client.send_crops(2'000, crops.crops, &frame_id), Result::kOk);
  EXPECT_NE(frame_id, 0u);

  ASSERT_TRUE(wait_until([&] {
    std::lock_guard lock(mutex);
    return !positions.empty();
  }));
  {
    std::lock_guard lock(mutex);
    EXPECT_EQ(positions[0].frame_id, frame_id);
    EXPECT_EQ(positions[0].t_ns, 2'000);
    EXPECT_DOUBLE_EQ(positions[0].x_m, 3.0);  // the fake server's 1 + crops
    EXPECT_EQ(positions[0].source, PositionSource::kVlp);
    EXPECT_EQ(positions[0].led_ids, std::vector<std::uint32_t>{3});
    EXPECT_DOUBLE_EQ(positions[0].covariance[0], 0.01);
  }
  ASSERT_TRUE(client.latest_position());
  EXPECT_EQ(client.latest_position()->frame_id, frame_id);
  const ClientStats stats = client.stats();
  EXPECT_EQ(stats.frames_submitted, 1u);
  EXPECT_EQ(stats.frames_sent, 1u);
  EXPECT_EQ(stats.crops_sent, 2u);
  EXPECT_EQ(stats.yaw_sent, 1u);
  EXPECT_EQ(server.yaws(), 1);
}

// A started client that holds samples for `sample_hold`.
std::unique_ptr<Client> holding_client(const FakeServer& server, std::chrono::milliseconds sample_hold) {
  ClientConfig config = config_for(server.port());
  config.sample_hold = sample_hold;
  auto client = std::make_unique<Client>(config);
  EXPECT_EQ(client->start(), Result::kOk);
  return client;
}

TEST(ClientLoopback, HeldSamplesGoOutAheadOfTheNextFrame) {
  FakeServer server;
  ASSERT_TRUE(server.start());
  const auto held = holding_client(server, 1'000ms);  // far longer than the test's pause
  Client& client = *held;
  ASSERT_EQ(client.wait_connected(15s), Result::kOk);
  for (int i = 0; i < 3; ++i) ASSERT_EQ(client.send_yaw(1'000 + i, 0.5, YawSource::kImu), Result::kOk);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(server.yaws(), 0) << "samples left before their hold ended and with no frame";
  Crops crops = make_crops(1, 16);
  ASSERT_EQ(client.send_crops(2'000, crops.crops), Result::kOk);
  ASSERT_TRUE(wait_until([&] { return server.frames() == 1; }));
  EXPECT_EQ(server.yaws_at_frames(), std::vector<int>{3}) << "the frame arrived before its samples";
  EXPECT_EQ(client.stats().yaw_sent, 3u);
}

TEST(ClientLoopback, TheFirstSampleAfterAFramesLightsGoesAtOnce) {
  FakeServer server;
  ASSERT_TRUE(server.start());
  const auto held = holding_client(server, 1'000ms);
  Client& client = *held;
  ASSERT_EQ(client.wait_connected(15s), Result::kOk);
  // One 16 px crop at row 20: its lowest row (35) is exposed 35 * 20 us +
  // 50 us = 0.75 ms after the frame's stamp, its last sensor row 9.63 ms.
  constexpr std::int64_t kFrameNs = 1'000'000'000;
  Crops crops = make_crops(1, 16);
  ASSERT_EQ(client.send_crops(kFrameNs, crops.crops), Result::kOk);
  ASSERT_TRUE(wait_until([&] { return server.frames() == 1; }));
  ASSERT_EQ(client.send_yaw(kFrameNs + 500'000, 0.5, YawSource::kImu), Result::kOk);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(server.yaws(), 0) << "a sample from before the light's exposure was not held";
  // After the light, before the frame's last row: the server can match the
  // frame with it, so it must not wait out the hold (1 s).
  ASSERT_EQ(client.send_yaw(kFrameNs + 2'000'000, 0.5, YawSource::kImu), Result::kOk);
  EXPECT_TRUE(wait_until([&] { return server.yaws() == 2; }, 700ms)) << "the sample the frame waits for was held";
}

TEST(ClientLoopback, HeldSamplesLeaveWhenTheHoldEndsWithoutAFrame) {
  for (const auto hold : {0ms, 100ms}) {
    FakeServer server;
    ASSERT_TRUE(server.start());
    const auto held = holding_client(server, hold);
    Client& client = *held;
    ASSERT_EQ(client.wait_connected(15s), Result::kOk);
    for (int i = 0; i < 3; ++i) ASSERT_EQ(client.send_yaw(1'000 + i, 0.5, YawSource::kImu), Result::kOk);
    EXPECT_TRUE(wait_until([&] { return server.yaws() == 3; })) << "hold " << hold.count() << " ms";
  }
}

TEST(ClientLoopback, StopWritesTheSamplesItHolds) {
  FakeServer server;
  ASSERT_TRUE(server.start());
  const auto held = holding_client(server, 1'000ms);
  Client& client = *held;
  ASSERT_EQ(client.wait_connected(15s), Result::kOk);
  for (int i = 0; i < 3; ++i) ASSERT_EQ(client.send_yaw(1'000 + i, 0.5, YawSource::kImu), Result::kOk);
  client.stop();
  EXPECT_TRUE(wait_until([&] { return server.yaws() == 3; })) << "samples held for a frame were lost at stop()";
}

TEST(ClientLoopback, FullFramesAreCroppedOnBoard) {
  FakeServer server;
  ASSERT_TRUE(server.start());
  Client client(config_for(server.port()));
  std::atomic<int> crops_seen{-1};
  Subscription sub = client.subscribe_positions([&](const Position& p) { crops_seen = static_cast<int>(p.x_m) - 1; });
  ASSERT_EQ(client.start(), Result::kOk);
  // A dark frame with one striped light of radius 30 px.
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(kWidthPx * kHeightPx), 15);
  for (int y = 0; y < kHeightPx; ++y) {
    for (int x = 0; x < kWidthPx; ++x) {
      const int dx = x - 200, dy = y - 150;
      if (dx * dx + dy * dy < 30 * 30 && (y / 6) % 2 == 0) frame[static_cast<std::size_t>(y * kWidthPx + x)] = 240;
    }
  }
  ASSERT_EQ(client.send_frame(1'000, GrayImage{frame.data(), kWidthPx, kHeightPx, kWidthPx}), Result::kOk);
  ASSERT_TRUE(wait_until([&] { return crops_seen >= 0; }));
  EXPECT_EQ(crops_seen.load(), 1) << "one light, one crop";
  EXPECT_EQ(client.send_frame(2'000, GrayImage{frame.data(), kWidthPx - 1, kHeightPx, kWidthPx}),
            Result::kInvalidArgument)
      << "not the camera's size";
}

TEST(ClientLoopback, ReconnectsAfterTheServerRestartsAndSaysHello) {
  FakeServer server;
  ASSERT_TRUE(server.start());
  const std::uint16_t port = server.port();
  Client client(config_for(port));
  StateLog log;
  Subscription sub = client.subscribe_connection_state([&](const ConnectionStatus& s) { log.add(s); });
  ASSERT_EQ(client.start(), Result::kOk);
  ASSERT_EQ(client.wait_connected(15s), Result::kOk);

  server.stop();
  ASSERT_TRUE(wait_until([&] { return log.count(ConnectionState::kBackoff) >= 1; }));
  // Data sent during the outage waits in the bounded buffers.
  EXPECT_EQ(client.send_yaw(5'000, 0.1, YawSource::kImu), Result::kOk);

  FakeServer restarted(FakeServerOptions{vlp::v1::RESULT_CODE_OK, false, port});
  ASSERT_TRUE(restarted.start());
  ASSERT_TRUE(wait_until([&] { return log.count(ConnectionState::kConnected) >= 2; }));
  EXPECT_TRUE(log.saw_after(ConnectionState::kBackoff, ConnectionState::kConnected));
  EXPECT_EQ(restarted.hellos(), 1) << "Hello is sent again on reconnect";
  ASSERT_TRUE(wait_until([&] { return restarted.yaws() == 1; })) << "the buffered yaw follows the Hello";
  EXPECT_EQ(client.stats().connects, 2u);
}

// Issue 12: a server that dies with frames unanswered costs latency, not
// answers. The next session gets those frames again, after the samples of
// the second before them, so it can match their yaw.
TEST(ClientLoopback, FramesLeftUnansweredAreWrittenAgainAfterAReconnect) {
  FakeServerOptions silent;
  silent.answer_frames = false;
  FakeServer server(silent);
  ASSERT_TRUE(server.start());
  const std::uint16_t port = server.port();
  ClientConfig config = config_for(port);
  config.sample_hold = 0ms;
  Client client(config);
  std::atomic<int> positions{0};
  Subscription sub = client.subscribe_positions([&](const Position&) { ++positions; });
  ASSERT_EQ(client.start(), Result::kOk);
  ASSERT_EQ(client.wait_connected(15s), Result::kOk);
  const Crops crops = make_crops(1, 16);
  ASSERT_EQ(client.send_yaw(1'000'000, 0.1, YawSource::kImu), Result::kOk);
  std::vector<std::uint64_t> ids(3);
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(client.send_crops(2'000'000 + i * 33'000'000, crops.crops, &ids[static_cast<std::size_t>(i)]),
              Result::kOk);
  }
  ASSERT_EQ(client.send_yaw(200'000'000, 0.2, YawSource::kImu), Result::kOk);
  ASSERT_TRUE(wait_until([&] { return server.frames() == 3 && server.yaws() == 2; }));
  EXPECT_EQ(positions.load(), 0);

  server.stop();
  FakeServer restarted(FakeServerOptions{vlp::v1::RESULT_CODE_OK, false, port});
  ASSERT_TRUE(restarted.start());
  ASSERT_TRUE(wait_until([&] { return positions.load() == 3; })) << positions.load();
  EXPECT_EQ(restarted.frame_ids(), ids);
  // Both samples went ahead of the frames.
  EXPECT_EQ(restarted.yaws_at_frames().front(), 2);
  EXPECT_EQ(client.stats().frames_resent, 3u);

  // Answered frames are not written again by a further reconnect.
  restarted.stop();
  FakeServer third(FakeServerOptions{vlp::v1::RESULT_CODE_OK, false, port});
  ASSERT_TRUE(third.start());
  ASSERT_TRUE(wait_until([&] { return client.stats().connects == 3; }));
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(third.frames(), 0);
  EXPECT_EQ(client.stats().frames_resent, 3u);
}

TEST(ClientLoopback, RefusedHandshakeIsReportedAndRetried) {
  FakeServer server(FakeServerOptions{vlp::v1::RESULT_CODE_UNKNOWN_BUILDING, false, 0});
  ASSERT_TRUE(server.start());
  Client client(config_for(server.port()));
  ASSERT_EQ(client.start(), Result::kOk);
  ASSERT_TRUE(wait_until([&] { return server.hellos() >= 2; })) << "keeps trying: the map may be uploaded later";
  ASSERT_TRUE(wait_until([&] { return client.connection_status().last_error == Result::kUnknownBuilding; }));
  EXPECT_NE(client.connection_state(), ConnectionState::kConnected);
}

TEST(ClientLoopback, NothingListeningMeansBackoffWithConnectionFailed) {
  FakeServer probe;
  ASSERT_TRUE(probe.start());
  const std::uint16_t port = probe.port();
  probe.stop();  // a port nobody listens on now
  Client client(config_for(port));
  ASSERT_EQ(client.start(), Result::kOk);
  ASSERT_TRUE(wait_until([&] { return client.connection_status().attempt >= 2; }));
  EXPECT_EQ(client.connection_status().last_error, Result::kConnectionFailed);
  EXPECT_EQ(client.wait_connected(0ms), Result::kTimeout);
}

TEST(ClientLoopback, StalledServerNeverBlocksSendsAndDropsTheOldest) {
  FakeServer server(FakeServerOptions{vlp::v1::RESULT_CODE_OK, true, 0});
  ASSERT_TRUE(server.start());
  ClientConfig config = config_for(server.port());
  config.max_queued_frames = 4;
  config.receive_timeout = 600s;  // the fake answers no Ping while stalled; keep the session
  config.ping_interval = 300s;
  Client client(config);
  ASSERT_EQ(client.start(), Result::kOk);
  ASSERT_EQ(client.wait_connected(15s), Result::kOk);

  // Noise does not compress: each frame is ~2 x 64 KiB on the wire, so the
  // socket buffers fill after a few dozen and the queues must shed frames.
  Crops crops = make_crops(2, 256);
  constexpr int kFrames = 300;
  for (int i = 0; i < kFrames; ++i) {
    ASSERT_EQ(client.send_crops(1'000 + i, crops.crops), Result::kOk) << "frame " << i;
    ASSERT_EQ(client.send_yaw(1'000 + i, 0.0, YawSource::kImu), Result::kOk);
  }
  ASSERT_TRUE(wait_until([&] { return client.stats().frames_dropped_queue > 0; }));
  const ClientStats stats = client.stats();
  EXPECT_EQ(stats.frames_submitted, static_cast<std::uint64_t>(kFrames));
  EXPECT_LE(stats.queued_frames, 2 * config.max_queued_frames) << "both on-board queues are bounded";
  EXPECT_LT(stats.frames_sent, static_cast<std::uint64_t>(kFrames));
  client.stop();  // must return although the server never reads
  EXPECT_EQ(client.connection_state(), ConnectionState::kStopped);
}

TEST(ClientLoopback, ClockOffsetComesFromPingPong) {
  FakeServer server;  // its clock runs exactly 1 s ahead
  ASSERT_TRUE(server.start());
  Client client(config_for(server.port()));
  ASSERT_EQ(client.start(), Result::kOk);
  ASSERT_TRUE(wait_until([&] { return client.stats().clock_offset_valid; }));
  const ClientStats stats = client.stats();
  // offset = ((t1 - t0) + (t2 - t3)) / 2 with t1 = t2 = t0 + 1 s.
  EXPECT_NEAR(static_cast<double>(stats.clock_offset_ns), 1e9 - static_cast<double>(stats.round_trip_ns) / 2.0, 1.0);
  EXPECT_GE(stats.round_trip_ns, 0);
}

TEST(ClientLoopback, SampleChecksReturnTheirCodes) {
  FakeServer server;
  ASSERT_TRUE(server.start());
  Client client(config_for(server.port()));
  ASSERT_EQ(client.start(), Result::kOk);
  EXPECT_EQ(client.send_yaw(100, std::nan(""), YawSource::kImu), Result::kInvalidValue);
  EXPECT_EQ(client.send_yaw(100, 0.0, YawSource::kImu), Result::kOk);
  EXPECT_EQ(client.send_yaw(100, 0.0, YawSource::kImu), Result::kTimestampOutOfOrder);
  EXPECT_EQ(client.send_yaw(50, 0.0, YawSource::kImu), Result::kTimestampOutOfOrder);
  EXPECT_EQ(client.send_odometry(Odometry{100, 0, 0, 0, 0, 0}), Result::kOk);
  EXPECT_EQ(client.send_odometry(Odometry{90, 0, 0, 0, 0, 0}), Result::kTimestampOutOfOrder);
  EXPECT_EQ(client.send_slam_pose(SlamPose{100, 0, 0, 0, 0}), Result::kInvalidArgument) << "not a survey session";
  Crops crops = make_crops(1, 16);
  crops.crops[0].roi_x_px = kWidthPx - 8;  // sticks out of the sensor
  EXPECT_EQ(client.send_crops(100, crops.crops), Result::kInvalidArgument);
  client.stop();
  EXPECT_EQ(client.send_yaw(200, 0.0, YawSource::kImu), Result::kNotConnected);
  EXPECT_EQ(client.start(), Result::kInvalidArgument) << "a stopped client stays stopped";
}

TEST(ClientLoopback, UnsubscribedCallbacksAreNotCalled) {
  FakeServer server;
  ASSERT_TRUE(server.start());
  Client client(config_for(server.port()));
  std::atomic<int> kept{0}, dropped{0};
  Subscription keep = client.subscribe_positions([&](const Position&) { ++kept; });
  Subscription drop = client.subscribe_positions([&](const Position&) { ++dropped; });
  drop.reset();
  ASSERT_EQ(client.start(), Result::kOk);
  Crops crops = make_crops(1, 16);
  ASSERT_EQ(client.send_crops(1'000, crops.crops), Result::kOk);
  ASSERT_TRUE(wait_until([&] { return kept > 0; }));
  EXPECT_EQ(dropped.load(), 0);
}

TEST(ClientLoopback, RecordsEverythingItSends) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("vlp-sdk-recording-" + std::to_string(std::random_device{}()));
  FakeServer server;
  ASSERT_TRUE(server.start());
  {
    ClientConfig config = config_for(server.port());
    config.recording_dir = dir.string();
    Client client(config);
    ASSERT_EQ(client.start(), Result::kOk);
    Crops crops = make_crops(2, 16);
    ASSERT_EQ(client.send_yaw(1'000, 0.25, YawSource::kImuMag), Result::kOk);
    ASSERT_EQ(client.send_odometry(Odometry{1'500, 1.0, 2.0, 0.3, 0.4, 0.05}), Result::kOk);
    ASSERT_EQ(client.send_crops(2'000, crops.crops), Result::kOk);
    ASSERT_TRUE(wait_until([&] { return client.stats().frames_sent == 1; }));
    client.stop();
    EXPECT_EQ(client.stats().recording_errors, 0u);
  }
  RecordingReadOptions options;
  options.require_map = false;
  auto recording = read_recording(dir, options);
  ASSERT_TRUE(recording.ok()) << recording.error().message;
  EXPECT_EQ(recording->meta.building, "lab-a");
  EXPECT_EQ(recording->meta.camera.width_px, kWidthPx);
  ASSERT_EQ(recording->frames.size(), 2u);
  EXPECT_EQ(recording->frames[0].t_ns, 2'000);
  EXPECT_EQ(recording->frames[0].roi_x, 10);
  EXPECT_EQ(recording->frames[1].roi_x, 27);
  ASSERT_EQ(recording->yaw.size(), 1u);
  EXPECT_EQ(recording->yaw[0].source, vlp::YawSource::kImuMag);
  ASSERT_EQ(recording->odom.size(), 1u);
  EXPECT_DOUBLE_EQ(recording->odom[0].wz_radps, 0.05);
  auto image = load_frame_image(*recording, recording->frames[1]);
  ASSERT_TRUE(image.ok()) << image.error().message;
  EXPECT_EQ(image->width_px, 16);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vlp::sdk
