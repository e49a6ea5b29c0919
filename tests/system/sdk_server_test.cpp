// The SDK against the real server over loopback: the server library on
// port 0 with a temporary map database, a simulated recording streamed
// through vlp::sdk::Client at its real rate, positions scored against the
// recording's truth; and reconnection across a server restart. Waits poll
// with generous deadlines; nothing asserts on how long anything took.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <vlp/client.h>

#include "evaluation/error_stats.h"
#include "evaluation/truth_track.h"
#include "recording/recording_reader.h"
#include "server/server.h"
#include "server/store_credential_source.h"
#include "server/store_map_source.h"
#include "storage/map_store.h"
#include "tests/system/simulated_run.h"
#include "tests/system/test_credentials.h"
#include "tests/system/test_tls.h"

namespace vlp {
namespace {

using namespace std::chrono_literals;

constexpr int kFrames = 150;  // 5 s of the moving scenario at 30 Hz

bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds deadline = 30s) {
  const auto end = std::chrono::steady_clock::now() + deadline;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return done();
}

std::filesystem::path temp_dir(const std::string& name) { return testing::temp_dir("vlp-sdk-system-", name); }

class SdkServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new std::filesystem::path(temp_dir("suite"));
    auto recording = testing::simulated_moving_run(*root_ / "recording", kFrames);
    ASSERT_TRUE(recording.ok()) << recording.error().message;
    recording_ = new Recording(std::move(*recording));
    robot_credential_ = new testing::TestCredential(
        testing::make_test_credential("robots", auth::Role::kRobot, recording_->meta.building));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*root_);
    delete recording_;
    delete root_;
    delete robot_credential_;
  }

  // A server on 127.0.0.1:port (0: any) over a fresh database holding the
  // recording's map.
  static std::unique_ptr<server::Server> start_server(const std::filesystem::path& dir, std::uint16_t port) {
    std::filesystem::create_directories(dir);
    auto opened = storage::MapStore::open(dir / "maps.db");
    EXPECT_TRUE(opened.ok()) << opened.error().message;
    if (!opened.ok()) return nullptr;
    std::shared_ptr<storage::MapStore> store = std::move(*opened);
    // The same credential in every store: a robot keeps its credential across a restart.
    testing::store_credential(*store, *robot_credential_);
    auto put = store->put_map(*recording_->map);
    EXPECT_TRUE(put.ok()) << put.error().message;
    server::ServerConfig config;
    config.listen_address = "127.0.0.1";
    config.port = port;
    config.data_dir = dir.string();
    config.admin_token = "system-test-bootstrap-admin";
    config.worker_threads = 2;
    config.log_level = "warn";
    testing::use_test_tls(config);
    auto s = std::make_unique<server::Server>(config, std::make_shared<server::StoreMapSource>(store),
                                              std::make_shared<server::StoreCredentialSource>(store));
    const Status started = s->start();
    EXPECT_TRUE(started.ok()) << started.error().message;
    return started.ok() ? std::move(s) : nullptr;
  }

  static sdk::ClientConfig client_config(std::uint16_t port) {
    sdk::ClientConfig config;
    config.endpoints = {"127.0.0.1:" + std::to_string(port)};
    config.tls.ca_file = testing::test_certificate("ca.pem");  // verified by IP: 127.0.0.1 is in its subjectAltName
    config.robot_id = "system-test-robot";
    config.credentials = robot_credential_->token;
    config.building = recording_->meta.building;
    const CameraModel& c = recording_->meta.camera;
    config.camera = {c.width_px, c.height_px, c.fx_px, c.fy_px, c.cx_px, c.cy_px, c.distortion, c.line_time_s,
                     c.exposure_s};
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) config.mount.rotation[static_cast<std::size_t>(r * 3 + k)] = recording_->meta.mount.rotation(r, k);
      config.mount.translation_m[static_cast<std::size_t>(r)] = recording_->meta.mount.translation_m(r);
    }
    config.sync_policy = sdk::SyncPolicy::kInterpolate;
    config.max_queued_frames = 16;
    config.reconnect_backoff_min = 20ms;
    config.reconnect_backoff_max = 200ms;
    return config;
  }

  static inline std::filesystem::path* root_ = nullptr;
  static inline Recording* recording_ = nullptr;
  static inline testing::TestCredential* robot_credential_ = nullptr;
};

TEST_F(SdkServerTest, PositionsOfASimulatedRunAreWithinBoundsOfTruth) {
  auto server = start_server(*root_ / "server-accuracy", 0);
  ASSERT_TRUE(server);
  sdk::Client client(client_config(server->port()));
  std::mutex mutex;
  std::vector<sdk::Position> positions;
  std::atomic<int> no_fixes{0};
  sdk::Subscription position_sub = client.subscribe_positions([&](const sdk::Position& p) {
    std::lock_guard lock(mutex);
    positions.push_back(p);
  });
  sdk::Subscription no_fix_sub = client.subscribe_no_fix([&](const sdk::NoFix&) { ++no_fixes; });
  ASSERT_EQ(client.start(), sdk::Result::kOk);
  ASSERT_EQ(client.wait_connected(30s), sdk::Result::kOk) << client.connection_status().message;

  // Merge the streams by the time each is available on a live robot: yaw
  // and odometry at their stamps, a frame when its readout ends.
  struct Event {
    TimeNs send_t_ns;
    int kind;  // 0 yaw, 1 odometry, 2 frame
    std::size_t index;
  };
  const Recording& rec = *recording_;
  const TimeNs readout_ns = s_to_ns(rec.meta.camera.height_px * rec.meta.camera.line_time_s + rec.meta.camera.exposure_s);
  std::vector<Event> events;
  for (std::size_t i = 0; i < rec.yaw.size(); ++i) events.push_back({rec.yaw[i].t_ns, 0, i});
  for (std::size_t i = 0; i < rec.odom.size(); ++i) events.push_back({rec.odom[i].t_ns, 1, i});
  for (std::size_t i = 0; i < rec.frames.size(); ++i) {
    if (i == 0 || rec.frames[i].t_ns != rec.frames[i - 1].t_ns) events.push_back({rec.frames[i].t_ns + readout_ns, 2, i});
  }
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.send_t_ns < b.send_t_ns; });

  std::map<std::uint64_t, TimeNs> frame_times;
  std::vector<GrayImage> images;
  const auto wall_start = std::chrono::steady_clock::now();
  for (const Event& e : events) {
    std::this_thread::sleep_until(wall_start + std::chrono::nanoseconds(e.send_t_ns - events.front().send_t_ns));
    if (e.kind == 0) {
      const YawRow& y = rec.yaw[e.index];
      ASSERT_EQ(client.send_yaw(y.t_ns, y.yaw_rad, sdk::YawSource::kImu), sdk::Result::kOk);
    } else if (e.kind == 1) {
      const OdomRow& o = rec.odom[e.index];
      ASSERT_EQ(client.send_odometry({o.t_ns, o.x_m, o.y_m, o.yaw_rad, o.vx_mps, o.wz_radps}), sdk::Result::kOk);
    } else {
      const TimeNs t_ns = rec.frames[e.index].t_ns;
      images.clear();
      std::vector<sdk::Crop> crops;
      for (std::size_t j = e.index; j < rec.frames.size() && rec.frames[j].t_ns == t_ns; ++j) {
        auto image = load_frame_image(rec, rec.frames[j]);
        ASSERT_TRUE(image.ok()) << image.error().message;
        images.push_back(std::move(*image));
      }
      std::size_t k = 0;
      for (std::size_t j = e.index; j < rec.frames.size() && rec.frames[j].t_ns == t_ns; ++j, ++k) {
        const GrayImage& img = images[k];
        crops.push_back({rec.frames[j].roi_x, rec.frames[j].roi_y, {img.pixels.data(), img.width_px, img.height_px, img.width_px}});
      }
      std::uint64_t frame_id = 0;
      ASSERT_EQ(client.send_crops(t_ns, crops, &frame_id), sdk::Result::kOk);
      frame_times[frame_id] = t_ns;
    }
  }
  const std::size_t frames_sent = frame_times.size();
  ASSERT_TRUE(wait_until([&] {
    std::lock_guard lock(mutex);
    return positions.size() + static_cast<std::size_t>(no_fixes.load()) >= frames_sent;
  })) << "every frame is answered with a Position or a NoFix";

  evaluation::TruthTrack truth(rec.truth);
  std::vector<double> errors_m;
  std::size_t vlp = 0;
  {
    std::lock_guard lock(mutex);
    for (const sdk::Position& p : positions) {
      ASSERT_TRUE(frame_times.count(p.frame_id)) << "answer for an unknown frame " << p.frame_id;
      EXPECT_EQ(p.t_ns, frame_times[p.frame_id]);
      if (p.source != sdk::PositionSource::kVlp) continue;
      ++vlp;
      const auto at = truth.at(p.t_ns, 50'000'000);
      ASSERT_TRUE(at);
      errors_m.push_back(std::hypot(p.x_m - at->x_m, p.y_m - at->y_m));
    }
  }
  const evaluation::ErrorStats stats = evaluation::summarize(errors_m);
  std::printf("frames %zu, VLP fixes %zu, no-fix %d; error mean %.1f cm, p90 %.1f cm, max %.1f cm\n", frames_sent, vlp,
              no_fixes.load(), stats.mean * 100, stats.p90 * 100, stats.max * 100);
  EXPECT_GE(vlp * 2, frames_sent) << "at least half of the frames with light give a VLP fix";
  EXPECT_LT(stats.p90, 0.10) << "p90 horizontal error under 10 cm";
  EXPECT_LT(stats.max, 0.50);
  EXPECT_EQ(client.stats().frames_dropped_queue, 0u);
  ASSERT_TRUE(client.latest_position());
  EXPECT_TRUE(client.stats().clock_offset_valid || client.stats().bytes_received > 0);
}

TEST_F(SdkServerTest, ReconnectsAfterTheServerRestarts) {
  auto server = start_server(*root_ / "server-restart-1", 0);
  ASSERT_TRUE(server);
  const std::uint16_t port = server->port();
  // The SDK's own reconnect schedule (200 ms doubling up to 10 s), not the
  // fixture's short one: what a robot in the field runs.
  sdk::ClientConfig config = client_config(port);
  config.reconnect_backoff_min = sdk::ClientConfig{}.reconnect_backoff_min;
  config.reconnect_backoff_max = sdk::ClientConfig{}.reconnect_backoff_max;
  sdk::Client client(config);
  std::mutex mutex;
  std::vector<sdk::ConnectionState> states;
  sdk::Subscription sub = client.subscribe_connection_state([&](const sdk::ConnectionStatus& s) {
    std::lock_guard lock(mutex);
    states.push_back(s.state);
  });
  const auto count = [&](sdk::ConnectionState state) {
    std::lock_guard lock(mutex);
    return std::count(states.begin(), states.end(), state);
  };
  ASSERT_EQ(client.start(), sdk::Result::kOk);
  ASSERT_EQ(client.wait_connected(30s), sdk::Result::kOk) << client.connection_status().message;

  server->request_stop();
  server->wait();
  server.reset();
  ASSERT_TRUE(wait_until([&] { return count(sdk::ConnectionState::kBackoff) >= 1; }));
  // Down for 6 s, as a restart of a real server may be: without the
  // restart cap the robot's wait would have grown to 3.2-6.4 s by now.
  std::this_thread::sleep_for(6s);

  auto restarted = start_server(*root_ / "server-restart-2", port);
  ASSERT_TRUE(restarted);
  const auto listening = std::chrono::steady_clock::now();
  ASSERT_TRUE(wait_until([&] { return count(sdk::ConnectionState::kConnected) >= 2; }))
      << client.connection_status().message;
  const auto back_ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - listening).count();
  std::printf("the session was back %lld ms after the restarted server listened\n", static_cast<long long>(back_ms));
  // The waits are at most 0.5 s after SHUTTING_DOWN: back within 1 s.
  EXPECT_LT(back_ms, 1000);
  {
    std::lock_guard lock(mutex);
    const auto backoff = std::find(states.begin(), states.end(), sdk::ConnectionState::kBackoff);
    ASSERT_NE(backoff, states.end());
    EXPECT_NE(std::find(backoff, states.end(), sdk::ConnectionState::kConnected), states.end())
        << "kBackoff, then kConnected";
  }
  EXPECT_EQ(client.stats().connects, 2u);
  restarted->request_stop();
  restarted->wait();
}

}  // namespace
}  // namespace vlp
