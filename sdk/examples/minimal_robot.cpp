// The smallest robot firmware: connect, stream camera frames and yaw, print
// the positions the server answers with.
//
//   minimal_robot HOST:PORT [BUILDING] [DURATION_S]
//
// The frames here are synthetic (a dark ceiling with one striped light) so
// the example runs without a camera; real firmware passes its camera's
// buffer to send_frame at its frame rate and its IMU yaw to send_yaw.

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <vlp/client.h>

namespace {

constexpr int kWidthPx = 640;
constexpr int kHeightPx = 480;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// A light of radius 30 px at the image centre, its rows striped as a
// rolling shutter sees an LED blinking at a few kHz.
std::vector<std::uint8_t> synthetic_frame(int stripe_phase) {
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(kWidthPx * kHeightPx), 20);
  for (int y = 0; y < kHeightPx; ++y) {
    for (int x = 0; x < kWidthPx; ++x) {
      const int dx = x - kWidthPx / 2, dy = y - kHeightPx / 2;
      const bool on = ((y + stripe_phase) / 6) % 2 == 0;
      if (dx * dx + dy * dy < 30 * 30 && on) pixels[static_cast<std::size_t>(y * kWidthPx + x)] = 230;
    }
  }
  return pixels;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s HOST:PORT [BUILDING] [DURATION_S]\n", argv[0]);
    return 2;
  }
  vlp::sdk::ClientConfig config;
  config.endpoints = {argv[1]};
  // TLS 1.3: the server's certificate is checked against this CA file
  // (VLP_CA_FILE); VLP_PLAIN=1 for a server configured with plain TCP.
  if (const char* plain = std::getenv("VLP_PLAIN"); plain != nullptr && std::string(plain) == "1") {
    config.tls.plaintext = true;
  } else if (const char* ca = std::getenv("VLP_CA_FILE")) {
    config.tls.ca_file = ca;
  }
  config.building = argc > 2 ? argv[2] : "lab-a";
  const double duration_s = argc > 3 ? std::atof(argv[3]) : 10.0;
  config.robot_id = "minimal-robot";
  config.camera = {kWidthPx, kHeightPx, 600.0, 600.0, 319.5, 239.5, {}, 2.0e-5, 5.0e-5};
  config.mount.translation_m = {0.05, 0.0, 0.20};

  vlp::sdk::Client client(config);
  // Callbacks run on the SDK's network thread: print and return.
  auto state_sub = client.subscribe_connection_state([](const vlp::sdk::ConnectionStatus& s) {
    std::printf("connection: %s %s%s%s\n", vlp::sdk::to_string(s.state), s.endpoint.c_str(),
                s.message.empty() ? "" : " - ", s.message.c_str());
  });
  auto position_sub = client.subscribe_positions([](const vlp::sdk::Position& p) {
    std::printf("position: frame %llu x=%.3f y=%.3f yaw=%.3f (%s)\n", static_cast<unsigned long long>(p.frame_id),
                p.x_m, p.y_m, p.yaw_rad, vlp::sdk::to_string(p.source));
  });
  auto no_fix_sub = client.subscribe_no_fix([](const vlp::sdk::NoFix& n) {
    std::printf("no fix: frame %llu: %s\n", static_cast<unsigned long long>(n.frame_id), vlp::sdk::to_string(n.reason));
  });

  if (const vlp::sdk::Result r = client.start(); r != vlp::sdk::Result::kOk) {
    std::fprintf(stderr, "start: %s: %s\n", vlp::sdk::to_string(r), client.connection_status().message.c_str());
    return 1;
  }

  // The control loop: yaw at 100 Hz, a frame every third tick (~33 Hz).
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
  int tick = 0;
  while (std::chrono::steady_clock::now() < end) {
    const std::int64_t t_ns = now_ns();
    (void)client.send_yaw(t_ns, 0.0, vlp::sdk::YawSource::kImu);
    if (tick % 3 == 0) {
      const auto pixels = synthetic_frame(tick);
      // Never blocks: the frame is copied into a bounded queue.
      (void)client.send_frame(t_ns, vlp::sdk::GrayImage{pixels.data(), kWidthPx, kHeightPx, kWidthPx});
    }
    ++tick;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  const vlp::sdk::ClientStats stats = client.stats();
  client.stop();
  std::printf("frames submitted %llu, sent %llu, dropped on board %llu; positions %llu\n",
              static_cast<unsigned long long>(stats.frames_submitted),
              static_cast<unsigned long long>(stats.frames_sent),
              static_cast<unsigned long long>(stats.frames_dropped_queue),
              static_cast<unsigned long long>(stats.positions_received));
  return 0;
}
