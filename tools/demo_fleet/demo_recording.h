#pragma once
// The recording the demo robots stream: the simulator's `moving` scenario
// rendered once in crops mode (what a robot sends) into the data folder and
// reused on later runs, then held in memory with its crops decoded, shared
// read-only by every robot.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/expected.h"
#include "core/image.h"
#include "recording/recording_types.h"

namespace vlp::demo {

// Frames rendered at most (the moving scenario runs 30 Hz).
inline constexpr int kMaxDemoFrames = 100'000;

struct DemoRecordingOptions {
  std::filesystem::path data_dir;
  int frames = 900;  // 30 s at 30 Hz; robots loop over it
  int width_px = 0;   // 0: the scenario's own sensor
  int height_px = 0;
  std::uint64_t seed = 1;
  int threads = 2;
  bool quiet = false;
};

struct DemoCrop {
  int roi_x_px = 0;
  int roi_y_px = 0;
  GrayImage image;
};

// One camera frame: all its crops (frames with no light have no entry).
struct DemoFrame {
  TimeNs t_ns = 0;
  std::vector<DemoCrop> crops;
};

// What a robot sends, in the order and at the robot-clock time it sends it.
// A frame is sent when its readout ends (exposure start + rows * line time
// + exposure), as a live robot can only send it then.
struct DemoEvent {
  enum class Kind { kYaw, kOdometry, kFrame };
  TimeNs send_t_ns = 0;
  Kind kind = Kind::kYaw;
  std::size_t index = 0;  // into recording.yaw, recording.odom or frames
};

struct DemoRecording {
  std::filesystem::path dir;
  Recording recording;  // meta, map, yaw, odom, truth (frames as rows)
  // Every camera frame: with its crops, or empty where no light was found.
  std::vector<DemoFrame> frames;
  std::vector<DemoEvent> events;  // sorted by send_t_ns
  TimeNs frame_interval_ns = 0;   // median spacing of the frames with light
};

// The folder a recording with these options is cached in.
std::filesystem::path demo_recording_dir(const DemoRecordingOptions& options);

// Renders the recording unless a complete one is cached, then loads it.
// The cache is complete when its marker file exists: rendering goes to a
// temporary folder renamed at the end, so an interrupted run leaves none.
Expected<std::shared_ptr<const DemoRecording>> prepare_demo_recording(const DemoRecordingOptions& options);

}  // namespace vlp::demo
