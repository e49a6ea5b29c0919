#include "tools/demo_fleet/demo_recording.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <system_error>

#include "recording/recording_reader.h"
#include "sim/recording_output.h"
#include "sim/scenario.h"
#include "sim/simulation.h"

namespace vlp::demo {

namespace {

constexpr const char* kCompleteMarker = ".complete";
constexpr const char* kScenario = "moving";

}  // namespace

std::filesystem::path demo_recording_dir(const DemoRecordingOptions& options) {
  std::string name = std::string(kScenario) + "-seed" + std::to_string(options.seed) + "-" +
                     std::to_string(options.frames) + "f";
  if (options.width_px > 0) name += "-" + std::to_string(options.width_px) + "x" + std::to_string(options.height_px);
  return options.data_dir / "demo-recordings" / name;
}

namespace {

Status render(const DemoRecordingOptions& options, const std::filesystem::path& dir) {
  sim::ScenarioOptions scenario_options;
  scenario_options.seed = options.seed;
  scenario_options.size = options.frames;
  if (options.width_px > 0) {
    scenario_options.width_px = options.width_px;
    scenario_options.height_px = options.height_px;
  }
  auto spec = sim::make_scenario(kScenario, scenario_options);
  if (!spec.ok()) return spec.error();
  sim::SimulationOptions sim_options;
  sim_options.seed = options.seed;
  auto simulation = sim::Simulation::create(*spec, sim_options);
  if (!simulation.ok()) return simulation.error();

  const std::filesystem::path partial = dir.string() + ".partial";
  std::error_code ec;
  std::filesystem::remove_all(partial, ec);
  std::filesystem::create_directories(partial.parent_path(), ec);
  sim::OutputOptions out;
  out.crops = true;
  out.threads = options.threads;
  out.overwrite = true;
  if (!options.quiet) {
    std::size_t last_percent = 101;
    out.progress = [last_percent](std::size_t done, std::size_t total) mutable {
      const std::size_t percent = total != 0 ? done * 100 / total : 100;
      if (percent == last_percent) return;
      last_percent = percent;
      std::fprintf(stderr, "\r  rendering the demo recording: %zu/%zu frames (%zu%%)", done, total, percent);
      if (done == total) std::fprintf(stderr, "\n");
    };
  }
  auto summary = sim::write_recording(*simulation, partial, out);
  if (!summary.ok()) return summary.error();
  std::ofstream(partial / kCompleteMarker) << "rendered by vlp-demo-fleet\n";
  std::filesystem::remove_all(dir, ec);
  std::filesystem::rename(partial, dir, ec);
  if (ec) return make_error(ErrorCode::kIoError, "rename " + partial.string() + " to " + dir.string() + ": " + ec.message());
  return Status::Ok();
}

// The camera's frame interval: the most common gap between frames with light.
TimeNs typical_frame_interval_ns(const std::vector<DemoFrame>& frames) {
  std::vector<TimeNs> gaps;
  for (std::size_t i = 1; i < frames.size(); ++i) gaps.push_back(frames[i].t_ns - frames[i - 1].t_ns);
  if (gaps.empty()) return 33'333'333;
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2), gaps.end());
  return gaps[gaps.size() / 2];
}

// A frame in which no light was found has no row in a recording of crops
// (recording format), but the camera took it and a robot would still send
// it, empty, so that the server answers it (with odometry) and the robot
// has a position for every frame. Puts those frames back on the camera's
// clock from the recording's start.
void add_frames_without_light(DemoRecording& demo) {
  const TimeNs interval_ns = demo.frame_interval_ns;
  std::vector<DemoFrame> all;
  all.reserve(demo.frames.size());
  for (DemoFrame& frame : demo.frames) {
    if (!all.empty()) {
      // Half an interval of slack: frame times are rounded to whole ns.
      for (TimeNs t = all.back().t_ns + interval_ns; t + interval_ns / 2 < frame.t_ns; t += interval_ns) {
        all.push_back(DemoFrame{t, {}});
      }
    }
    all.push_back(std::move(frame));
  }
  demo.frames = std::move(all);
}

void build_events(DemoRecording& demo) {
  const CameraModel& camera = demo.recording.meta.camera;
  const TimeNs readout_ns = s_to_ns(camera.height_px * camera.line_time_s + camera.exposure_s);
  auto& events = demo.events;
  // Robots loop over the span of the camera frames: the simulator's sensor
  // streams run on to the end of the trajectory's last lap, and a robot
  // starting out there would send samples and no frames.
  const TimeNs from_ns = demo.frames.front().t_ns - demo.frame_interval_ns;
  const TimeNs to_ns = demo.frames.back().t_ns + readout_ns;
  const auto within = [&](TimeNs t_ns) { return t_ns >= from_ns && t_ns <= to_ns; };
  for (std::size_t i = 0; i < demo.recording.yaw.size(); ++i) {
    if (within(demo.recording.yaw[i].t_ns)) events.push_back(DemoEvent{demo.recording.yaw[i].t_ns, DemoEvent::Kind::kYaw, i});
  }
  for (std::size_t i = 0; i < demo.recording.odom.size(); ++i) {
    if (within(demo.recording.odom[i].t_ns)) {
      events.push_back(DemoEvent{demo.recording.odom[i].t_ns, DemoEvent::Kind::kOdometry, i});
    }
  }
  for (std::size_t i = 0; i < demo.frames.size(); ++i) {
    events.push_back(DemoEvent{demo.frames[i].t_ns + readout_ns, DemoEvent::Kind::kFrame, i});
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const DemoEvent& a, const DemoEvent& b) { return a.send_t_ns < b.send_t_ns; });
}

}  // namespace

Expected<std::shared_ptr<const DemoRecording>> prepare_demo_recording(const DemoRecordingOptions& options) {
  if (options.frames < 1 || options.frames > kMaxDemoFrames) {
    return make_error(ErrorCode::kInvalidArgument,
                      "frames: " + std::to_string(options.frames) + " outside 1.." + std::to_string(kMaxDemoFrames));
  }
  const std::filesystem::path dir = demo_recording_dir(options);
  if (!std::filesystem::exists(dir / kCompleteMarker)) {
    if (!options.quiet) std::fprintf(stderr, "vlp-demo-fleet: rendering %s (once; cached afterwards)\n", dir.c_str());
    if (Status rendered = render(options, dir); !rendered.ok()) return rendered.error();
  }
  auto recording = read_recording(dir);
  if (!recording.ok()) return recording.error();
  if (recording->truth.empty()) return make_error(ErrorCode::kNotFound, dir.string() + ": no truth.csv");

  auto demo = std::make_shared<DemoRecording>();
  demo->dir = dir;
  for (const FrameRow& row : recording->frames) {
    auto image = load_frame_image(*recording, row);
    if (!image.ok()) return image.error();
    if (demo->frames.empty() || demo->frames.back().t_ns != row.t_ns) demo->frames.push_back(DemoFrame{row.t_ns, {}});
    demo->frames.back().crops.push_back(DemoCrop{row.roi_x, row.roi_y, std::move(*image)});
  }
  if (demo->frames.empty()) return make_error(ErrorCode::kNotFound, dir.string() + ": no frames with light");
  demo->recording = std::move(*recording);
  demo->frame_interval_ns = typical_frame_interval_ns(demo->frames);
  add_frames_without_light(*demo);
  build_events(*demo);
  return std::shared_ptr<const DemoRecording>(std::move(demo));
}

}  // namespace vlp::demo
