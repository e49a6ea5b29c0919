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

void build_events(DemoRecording& demo) {
  const CameraModel& camera = demo.recording.meta.camera;
  const TimeNs readout_ns = s_to_ns(camera.height_px * camera.line_time_s + camera.exposure_s);
  auto& events = demo.events;
  for (std::size_t i = 0; i < demo.recording.yaw.size(); ++i) {
    events.push_back(DemoEvent{demo.recording.yaw[i].t_ns, DemoEvent::Kind::kYaw, i});
  }
  for (std::size_t i = 0; i < demo.recording.odom.size(); ++i) {
    events.push_back(DemoEvent{demo.recording.odom[i].t_ns, DemoEvent::Kind::kOdometry, i});
  }
  for (std::size_t i = 0; i < demo.frames.size(); ++i) {
    events.push_back(DemoEvent{demo.frames[i].t_ns + readout_ns, DemoEvent::Kind::kFrame, i});
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const DemoEvent& a, const DemoEvent& b) { return a.send_t_ns < b.send_t_ns; });
  std::vector<TimeNs> gaps;
  for (std::size_t i = 1; i < demo.frames.size(); ++i) gaps.push_back(demo.frames[i].t_ns - demo.frames[i - 1].t_ns);
  std::sort(gaps.begin(), gaps.end());
  demo.frame_interval_ns = gaps.empty() ? 33'333'333 : gaps[gaps.size() / 2];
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
  build_events(*demo);
  return std::shared_ptr<const DemoRecording>(std::move(demo));
}

}  // namespace vlp::demo
