#pragma once
// Pieces the standard scenarios share: the camera of the paper's robot, the
// mount, frame clocks and frequency plans.

#include <cstdint>
#include <string>
#include <vector>

#include "core/camera_model.h"
#include "core/expected.h"
#include "core/led_map.h"
#include "sim/scenario.h"
#include "sim/trajectory.h"

namespace vlp::sim {

// 2048x1536 with fx = fy = 2196 px (about 50 degrees horizontally), or the
// size the options ask for with the focal length scaled to keep the field of
// view. Exposure 50 us.
inline constexpr int kScenarioWidthPx = 2048;
Expected<CameraModel> scenario_camera(const ScenarioOptions& options, double line_time_s);
// Upward camera, image x along base_link x, 5 cm ahead of and 20 cm above base_link.
Mount scenario_mount();

// `count` planned frequencies in [min_hz, max_hz] for the line time.
Expected<std::vector<double>> planned_frequencies(std::size_t count, double min_hz, double max_hz,
                                                  double line_time_s);

// Frame times at rate_hz from start_s while they stay before end_s, at most max_frames.
std::vector<double> frame_clock(double start_s, double end_s, double rate_hz, std::size_t max_frames);

// size from the options within [1, max], or the default.
Expected<int> scenario_size(const ScenarioOptions& options, int default_size, int max_size, const char* what);

// What every standard scenario starts from: its name and description, the
// standard camera at line_time_s, the mount, the building and the yaw
// noise the options ask for (0.3 degree by default).
Expected<ScenarioSpec> base_scenario(const ScenarioOptions& options, const std::string& name,
                                     const std::string& description, double line_time_s);

// How a scenario that streams frames at kFrameRateHz ends: hold still until
// the last of `frames` frames from first_frame_s is read out, then build the
// trajectory, set the frame times and validate the whole spec.
Status finish_streaming_scenario(ScenarioSpec& spec, TrajectoryBuilder& builder, double first_frame_s, int frames);

inline constexpr double kDegToRad = 0.017453292519943295;

}  // namespace vlp::sim

namespace vlp::sim {

inline constexpr double kPaperCeilingHeightM = 2.73;
inline constexpr double kPaperLedDiameterM = 0.15;
inline constexpr double kFrameRateHz = 30.0;

Led make_led(std::uint32_t id, double frequency_hz, double x_m, double y_m,
             double z_m = kPaperCeilingHeightM, double diameter_m = kPaperLedDiameterM);

// A non-modulated ceiling light: a strip light (rectangle) or a plain disc.
LightSource make_strip_light(double x_m, double y_m, double z_m, double length_m, double width_m,
                             double yaw_rad, double peak_dn);
LightSource make_disc_light(double x_m, double y_m, double z_m, double diameter_m, double peak_dn);

// Time the last frame needs: frames at kFrameRateHz from start_s, plus the readout.
double frames_end_s(const CameraModel& camera, double start_s, int frames);

}  // namespace vlp::sim
