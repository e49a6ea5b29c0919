#pragma once
// Renders one full 8-bit frame of an upward rolling-shutter camera: every
// sensor row is exposed over its own window [t + r * line_time_s,
// + exposure_s] from the camera pose at the middle of that window, each light
// contributes the exact fraction of the window it was on, and the optics
// and sensor add blur, vignetting, shot and read noise, saturation and
// quantisation.
//
// Cost is kept to the lights: each light is ray-traced only inside its
// bounding box (pixel -> undistorted ray from a lookup table -> the light's
// plane), and the rest of the frame is the dim background with noise taken
// from a precomputed tile at a random offset per row.

#include <cstdint>
#include <memory>
#include <vector>

#include "core/camera_model.h"
#include "core/expected.h"
#include "core/image.h"
#include "core/roi.h"
#include "sim/camera_pose.h"
#include "sim/light_source.h"
#include "sim/trajectory.h"

namespace vlp::sim {

// The point-spread function's wide wing: scatter in the lens and the
// sensor stack that spreads `fraction` of the light reaching the sensor
// over exp(-r / length_px) / (2 pi length_px^2) about where it lands. It is
// fixed on the sensor, so its length is in pixels (it follows the pixel
// pitch, not the focal length), and the halo it makes around a light holds
// that light's flux: the emitter's image area times its level. Seen only
// around lights far above full scale: a bare LED's bloom, which carries the
// stripes (sim/led_models.h has the one measured on the Luxapose photos).
struct PsfWing {
  double fraction = 0.0;   // 0: no wing
  double length_px = 10.0;
};

inline constexpr double kMaxPsfWingFraction = 0.5;
inline constexpr double kMaxPsfWingLengthPx = 100.0;

struct OpticsParams {
  double blur_sigma_px = 0.8;         // Gaussian point-spread function
  double edge_width_px = 1.0;         // width of a light's soft edge (anti-aliasing)
  PsfWing psf_wing;                   // disc lights only
  double vignetting_strength = 1.0;   // exponent on cos^4 of the field angle; 0: none
  // A dark ceiling at a 50 us exposure: a few DN with under 1 DN of noise,
  // which also keeps mostly-dark full frames small as PNG.
  double background_dn = 3.0;         // the dark ceiling's level at the image centre
  double gain_dn_per_electron = 0.1;  // shot noise: variance_dn = gain * mean_dn (2550 e- full well)
  double read_noise_dn = 0.5;         // 1 sigma
  // Room light on the ceiling as a fraction of full scale (255 DN), added to
  // background_dn before vignetting and noise: 0.02 is 5.1 DN.
  double ambient_fraction = 0.0;
  // The camera's output encoding: an 8-bit value is 255 (s / 255)^(1 / gamma)
  // of the linear signal s after noise and saturation (an sRGB-like image
  // pipeline: 2.2). 1 is a linear (raw) output.
  double gamma = 1.0;
};

Status validate(const OpticsParams& optics);

// Background level of `optics` at the image centre, ambient light included.
double background_level_dn(const OpticsParams& optics);

// The wing's level, in DN, at r_px from the centre of a disc light of
// level peak_dn whose image has radius radius_px (R): the disc convolved
// with the wing's kernel K, in its far-field form fraction peak pi R^2 K(r)
// (2 l / R) I1(R / l). For R up to 0.6 of the length l (bare LEDs') that is
// within 8 % of the exact convolution at the disc's edge and 2 % from two
// lengths out; the saturated core hides the rest.
double psf_wing_dn(const PsfWing& wing, double peak_dn, double radius_px, double r_px);

// How far from a disc light's centre its wing still reaches half a DN (0
// without a wing).
double psf_wing_reach_px(const PsfWing& wing, double peak_dn, double radius_px);

// Everything that shapes the picture. Immutable once a renderer holds it.
struct RenderScene {
  CameraModel camera;
  Mount mount;
  OpticsParams optics;
  std::vector<LightSource> lights;
  Trajectory trajectory;  // base_link in the map frame; times from its start
};

// One light's footprint in a rendered frame.
struct RenderedLight {
  std::size_t light_index = 0;  // into RenderScene::lights
  Roi box;                      // clipped to the sensor, blur margin included
  bool fully_in_view = false;   // the outline (no margin) lies inside the sensor
};

struct RenderedFrame {
  GrayImage image;
  std::vector<RenderedLight> lights;
};

// Per-thread working memory, reused between frames.
class RenderScratch {
 public:
  RenderScratch() = default;

 private:
  friend class SceneRenderer;
  std::vector<float> signal;  // full frame, kept all-zero between frames
  std::vector<float> box;
  std::vector<float> wing;  // a light's point-spread wing, per pixel of its box
  std::vector<float> blur;
  std::vector<CameraPose> row_poses;
  std::vector<double> row_fraction;
};

// Thread-safe: render() is const and touches only the caller's scratch and
// output, so several threads may render frames of one scene at once. A frame
// depends only on the scene, its time and its seed.
class SceneRenderer {
 public:
  // Builds the per-camera tables (undistorted ray and vignetting per pixel,
  // background) and the noise tables drawn from noise_seed. Errors: invalid
  // camera, mount, optics or lights.
  static Expected<std::shared_ptr<const SceneRenderer>> create(RenderScene scene, std::uint64_t noise_seed);

  // frame_time_s: start of row 0's exposure, on the trajectory's clock.
  void render(double frame_time_s, std::uint64_t frame_seed, RenderScratch& scratch, RenderedFrame& out) const;

  const RenderScene& scene() const { return scene_; }

  // Undistorted normalized coordinates of pixel (u, v) (from the table).
  Eigen::Vector2d normalized_at(int u_px, int v_px) const;

  struct Tables;  // defined in the .cpp
  SceneRenderer(RenderScene scene, std::shared_ptr<const Tables> tables);

 private:
  void render_light(std::size_t index, const Roi& box, double frame_time_s, RenderScratch& scratch) const;
  void finish_box(const Roi& box, std::uint64_t seed, RenderScratch& scratch, GrayImage& image) const;

  RenderScene scene_;
  std::shared_ptr<const Tables> tables_;
};

}  // namespace vlp::sim
