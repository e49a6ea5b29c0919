#include "sim/frame_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "sim/gaussian_blur.h"
#include "sim/random.h"

namespace vlp::sim {
namespace {

// Background noise is read from this many precomputed values at a random
// offset per row: large enough that rows do not visibly repeat.
constexpr std::size_t kNoiseTileValues = std::size_t{1} << 20;
// Standard normal draws for light pixels, indexed by 16 random bits.
constexpr std::size_t kNormalTableSize = std::size_t{1} << 16;
constexpr double kMaxDn = 255.0;
// A gamma-encoded output is looked up from the linear signal in steps of
// 1/kEncodeStepsPerDn DN: finer than the 8-bit steps of the output's dark
// end, where gamma spreads one linear DN over several output values.
constexpr int kEncodeStepsPerDn = 16;
constexpr int kEncodeTableSize = 255 * kEncodeStepsPerDn + 1;
// Per-light box seeds are derived from the frame seed with this stride.
constexpr std::uint64_t kBoxSeedStride = 0x9E3779B97F4A7C15ull;

int clamp_int(int v, int lo, int hi) { return std::min(std::max(v, lo), hi); }

}  // namespace

struct SceneRenderer::Tables {
  std::vector<float> normalized;       // (x, y) per pixel, row-major
  std::vector<float> vignette;         // irradiance factor per pixel, 1 on axis
  std::vector<std::uint8_t> background;  // rounded background level per pixel
  std::vector<std::int8_t> noise_tile;   // rounded background noise
  std::vector<float> normals;            // N(0, 1)
  // Gamma-encoded output only (gamma != 1): the background and its noise in
  // linear DN, and the encoding from linear DN to the output value.
  std::vector<float> background_linear;
  std::vector<float> noise_linear;
  std::vector<std::uint8_t> encode;
  bool encoded() const { return !encode.empty(); }
  std::uint8_t encode_dn(double linear_dn) const {
    const double i = std::clamp(linear_dn * kEncodeStepsPerDn, 0.0, static_cast<double>(kEncodeTableSize - 1));
    return encode[static_cast<std::size_t>(std::lround(i))];
  }
};

double background_level_dn(const OpticsParams& optics) {
  return optics.background_dn + optics.ambient_fraction * kMaxDn;
}

Status validate(const OpticsParams& optics) {
  auto check = [](double v, double lo, double hi, const char* name) -> Status {
    if (!std::isfinite(v) || v < lo || v > hi)
      return make_error(ErrorCode::kInvalidArgument, std::string("optics ") + name + " " + std::to_string(v) +
                                                         " outside [" + std::to_string(lo) + ", " +
                                                         std::to_string(hi) + "]");
    return Status::Ok();
  };
  for (const Status& s : {check(optics.blur_sigma_px, 0.0, 10.0, "blur_sigma_px"),
                          check(optics.edge_width_px, 0.05, 10.0, "edge_width_px"),
                          check(optics.psf_wing.fraction, 0.0, kMaxPsfWingFraction, "psf_wing.fraction"),
                          check(optics.psf_wing.length_px, 0.5, kMaxPsfWingLengthPx, "psf_wing.length_px"),
                          check(optics.vignetting_strength, 0.0, 4.0, "vignetting_strength"),
                          check(optics.background_dn, 0.0, 255.0, "background_dn"),
                          check(optics.gain_dn_per_electron, 0.0, 100.0, "gain_dn_per_electron"),
                          check(optics.read_noise_dn, 0.0, 50.0, "read_noise_dn"),
                          check(optics.ambient_fraction, 0.0, 0.5, "ambient_fraction"),
                          check(optics.gamma, 0.25, 4.0, "gamma")}) {
    if (!s.ok()) return s;
  }
  if (background_level_dn(optics) > kMaxDn)
    return make_error(ErrorCode::kInvalidArgument, "optics background_dn + ambient " +
                                                       std::to_string(background_level_dn(optics)) + " DN over " +
                                                       std::to_string(kMaxDn));
  return Status::Ok();
}

double psf_wing_dn(const PsfWing& wing, double peak_dn, double radius_px, double r_px) {
  if (!(wing.fraction > 0.0) || !(radius_px > 0.0)) return 0.0;
  const double l = wing.length_px, x = radius_px / l;
  // (2 / x) I1(x): the disc's spread against a point of the same flux.
  const double extended = 2.0 * std::cyl_bessel_i(1.0, x) / x;
  return wing.fraction * peak_dn * 0.5 * x * x * extended * std::exp(-r_px / l);
}

double psf_wing_reach_px(const PsfWing& wing, double peak_dn, double radius_px) {
  constexpr double kNegligibleDn = 0.5;
  const double at_centre_dn = psf_wing_dn(wing, peak_dn, radius_px, 0.0);
  if (!(at_centre_dn > kNegligibleDn)) return 0.0;
  return wing.length_px * std::log(at_centre_dn / kNegligibleDn);
}

SceneRenderer::SceneRenderer(RenderScene scene, std::shared_ptr<const Tables> tables)
    : scene_(std::move(scene)), tables_(std::move(tables)) {}

Expected<std::shared_ptr<const SceneRenderer>> SceneRenderer::create(RenderScene scene, std::uint64_t noise_seed) {
  if (Status s = validate(scene.camera); !s.ok()) return s.error();
  if (Status s = validate(scene.mount); !s.ok()) return s.error();
  if (Status s = validate(scene.optics); !s.ok()) return s.error();
  if (scene.lights.size() > kMaxLightSources)
    return make_error(ErrorCode::kLimitExceeded, "scene has " + std::to_string(scene.lights.size()) +
                                                     " lights, more than " + std::to_string(kMaxLightSources));
  for (std::size_t i = 0; i < scene.lights.size(); ++i) {
    if (Status s = validate(scene.lights[i]); !s.ok())
      return make_error(s.error().code, "light " + std::to_string(i) + ": " + s.error().message);
  }

  const CameraModel& cam = scene.camera;
  const auto w = static_cast<std::size_t>(cam.width_px), h = static_cast<std::size_t>(cam.height_px);
  auto tables = std::make_shared<Tables>();
  tables->normalized.resize(2 * w * h);
  tables->vignette.resize(w * h);
  tables->background.resize(w * h);
  const double background_dn = background_level_dn(scene.optics);
  const bool encoded = scene.optics.gamma != 1.0;
  if (encoded) tables->background_linear.resize(w * h);
  const bool distorted = std::any_of(cam.distortion.begin(), cam.distortion.end(), [](double d) { return d != 0.0; });
  for (std::size_t v = 0; v < h; ++v) {
    for (std::size_t u = 0; u < w; ++u) {
      const Eigen::Vector2d pixel(static_cast<double>(u), static_cast<double>(v));
      const Eigen::Vector2d n = distorted ? undistort_pixel(cam, pixel)
                                          : Eigen::Vector2d((pixel.x() - cam.cx_px) / cam.fx_px,
                                                            (pixel.y() - cam.cy_px) / cam.fy_px);
      const std::size_t i = v * w + u;
      tables->normalized[2 * i] = static_cast<float>(n.x());
      tables->normalized[2 * i + 1] = static_cast<float>(n.y());
      // cos^4 of the field angle is (1 + r^2)^-2 for normalized radius r.
      const double vig = std::pow(1.0 + n.squaredNorm(), -2.0 * scene.optics.vignetting_strength);
      tables->vignette[i] = static_cast<float>(vig);
      tables->background[i] = static_cast<std::uint8_t>(std::clamp(std::lround(background_dn * vig), 0L, 255L));
      if (encoded) tables->background_linear[i] = static_cast<float>(background_dn * vig);
    }
  }
  RandomStream rng(noise_seed, RandomStreamId::kNoiseTables);
  const double bg_sigma = std::sqrt(scene.optics.gain_dn_per_electron * background_dn +
                                    scene.optics.read_noise_dn * scene.optics.read_noise_dn);
  tables->noise_tile.resize(kNoiseTileValues + w);
  for (auto& n : tables->noise_tile)
    n = static_cast<std::int8_t>(std::clamp(std::lround(rng.normal(0.0, bg_sigma)), -127L, 127L));
  tables->normals.resize(kNormalTableSize);
  for (auto& n : tables->normals) n = static_cast<float>(rng.normal());
  if (encoded) {
    // Drawn after the linear tables, so a linear output's noise is the same
    // whether or not this code exists.
    tables->noise_linear.resize(kNoiseTileValues + w);
    for (auto& n : tables->noise_linear) n = static_cast<float>(rng.normal(0.0, bg_sigma));
    tables->encode.resize(kEncodeTableSize);
    for (int i = 0; i < kEncodeTableSize; ++i) {
      const double linear = static_cast<double>(i) / kEncodeStepsPerDn;
      tables->encode[static_cast<std::size_t>(i)] =
          static_cast<std::uint8_t>(std::lround(kMaxDn * std::pow(linear / kMaxDn, 1.0 / scene.optics.gamma)));
    }
  }

  return std::shared_ptr<const SceneRenderer>(std::make_shared<SceneRenderer>(std::move(scene), std::move(tables)));
}

Eigen::Vector2d SceneRenderer::normalized_at(int u_px, int v_px) const {
  const std::size_t i = static_cast<std::size_t>(v_px) * static_cast<std::size_t>(scene_.camera.width_px) +
                        static_cast<std::size_t>(u_px);
  return {tables_->normalized[2 * i], tables_->normalized[2 * i + 1]};
}

void SceneRenderer::render(double frame_time_s, std::uint64_t frame_seed, RenderScratch& scratch,
                           RenderedFrame& out) const {
  const CameraModel& cam = scene_.camera;
  const int w = cam.width_px, h = cam.height_px;
  const auto pixels = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (out.image.width_px != w || out.image.height_px != h) out.image = GrayImage(w, h);
  out.lights.clear();
  if (scratch.signal.size() != pixels) scratch.signal.assign(pixels, 0.0f);

  // Camera pose per row, at the middle of the row's exposure window.
  scratch.row_poses.resize(static_cast<std::size_t>(h));
  auto row_pose_time_s = [&](int row) { return frame_time_s + cam.row_mid_exposure_s(row); };
  const Pose2 first = scene_.trajectory.pose_at(row_pose_time_s(0));
  const Pose2 last = scene_.trajectory.pose_at(row_pose_time_s(h - 1));
  const Pose2 middle = scene_.trajectory.pose_at(row_pose_time_s(h / 2));
  auto same = [](const Pose2& a, const Pose2& b) {
    return a.x_m == b.x_m && a.y_m == b.y_m && a.z_m == b.z_m && a.yaw_rad == b.yaw_rad;
  };
  if (same(first, last) && same(first, middle)) {
    std::fill(scratch.row_poses.begin(), scratch.row_poses.end(), camera_pose_in_map(first, scene_.mount));
  } else {
    for (int r = 0; r < h; ++r)
      scratch.row_poses[static_cast<std::size_t>(r)] =
          camera_pose_in_map(scene_.trajectory.pose_at(row_pose_time_s(r)), scene_.mount);
  }

  // Background and its noise for the whole frame.
  FastRandom rng(frame_seed);
  const std::size_t max_offset = tables_->noise_tile.size() - static_cast<std::size_t>(w) + 1;
  for (int y = 0; y < h; ++y) {
    const std::size_t offset = rng.next_u64() % max_offset;
    const std::size_t row_start = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    std::uint8_t* o = out.image.row(y);
    if (tables_->encoded()) {
      const float* noise = tables_->noise_linear.data() + offset;
      const float* base = tables_->background_linear.data() + row_start;
      for (int x = 0; x < w; ++x) o[x] = tables_->encode_dn(static_cast<double>(base[x] + noise[x]));
      continue;
    }
    const std::int8_t* noise = tables_->noise_tile.data() + offset;
    const std::uint8_t* base = tables_->background.data() + row_start;
    for (int x = 0; x < w; ++x) {
      const int v = base[x] + noise[x];
      o[x] = static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
    }
  }

  // Lights: bounding box over the frame's readout, traced, blurred, summed.
  const int margin = gaussian_radius_px(scene_.optics.blur_sigma_px) +
                     static_cast<int>(std::ceil(scene_.optics.edge_width_px)) + 2;
  const CameraPose& pose_first = scratch.row_poses.front();
  const CameraPose& pose_middle = scratch.row_poses[static_cast<std::size_t>(h / 2)];
  const CameraPose& pose_last = scratch.row_poses.back();
  for (std::size_t i = 0; i < scene_.lights.size(); ++i) {
    const LightSource& light = scene_.lights[i];
    std::optional<PixelExtent> extent;
    for (const CameraPose* pose : {&pose_first, &pose_middle, &pose_last}) {
      if (auto e = light_image_extent(cam, *pose, light)) {
        if (extent) {
          extent->include(*e);
        } else {
          extent = e;
        }
      }
    }
    if (!extent) continue;
    // The wing reaches from the disc's centre; its image radius is about
    // half the extent's smaller side (the extent also spans the motion).
    const double radius_px = 0.5 * std::min(extent->max_u_px - extent->min_u_px, extent->max_v_px - extent->min_v_px);
    const double wing_beyond_px =
        light.shape == LightShape::kDisc
            ? psf_wing_reach_px(scene_.optics.psf_wing, light.peak_dn, radius_px) - radius_px
            : 0.0;
    const int halo = static_cast<int>(std::ceil(std::max(halo_reach_px(light, cam.fx_px), wing_beyond_px)));
    extent->min_u_px -= halo;
    extent->min_v_px -= halo;
    extent->max_u_px += halo;
    extent->max_v_px += halo;
    // Far outside the sensor: skip before converting to int.
    if (extent->max_u_px < -margin || extent->max_v_px < -margin || extent->min_u_px > w + margin ||
        extent->min_v_px > h + margin)
      continue;
    const int x0 = clamp_int(static_cast<int>(std::floor(extent->min_u_px)) - margin, 0, w - 1);
    const int y0 = clamp_int(static_cast<int>(std::floor(extent->min_v_px)) - margin, 0, h - 1);
    const int x1 = clamp_int(static_cast<int>(std::ceil(extent->max_u_px)) + margin, 0, w - 1);
    const int y1 = clamp_int(static_cast<int>(std::ceil(extent->max_v_px)) + margin, 0, h - 1);
    if (x1 < x0 || y1 < y0) continue;
    const Roi box{x0, y0, x1 - x0 + 1, y1 - y0 + 1};
    render_light(i, box, frame_time_s, scratch);
    // The outline, not the halo, decides whether the light is in view.
    PixelExtent outline = *extent;
    outline.min_u_px += halo;
    outline.min_v_px += halo;
    outline.max_u_px -= halo;
    outline.max_v_px -= halo;
    out.lights.push_back(RenderedLight{i, box, fully_in_view(cam, outline, 0.0)});
  }
  for (std::size_t k = 0; k < out.lights.size(); ++k)
    finish_box(out.lights[k].box, frame_seed + kBoxSeedStride * (k + 1), scratch, out.image);
}

void SceneRenderer::render_light(std::size_t index, const Roi& box, double frame_time_s,
                                 RenderScratch& scratch) const {
  const CameraModel& cam = scene_.camera;
  const LightSource& light = scene_.lights[index];
  const auto bw = static_cast<std::size_t>(box.width_px);
  scratch.box.assign(bw * static_cast<std::size_t>(box.height_px), 0.0f);
  const double radius_m = 0.5 * light.diameter_m;
  const double half_l = 0.5 * light.length_m, half_w = 0.5 * light.width_m;
  const double cos_yaw = std::cos(light.yaw_rad), sin_yaw = std::sin(light.yaw_rad);
  const double ramp_per_depth = scene_.optics.edge_width_px / cam.fx_px;  // metres of edge per metre of depth
  const bool disc = light.shape == LightShape::kDisc;
  const PsfWing& wing = scene_.optics.psf_wing;
  const bool winged = disc && wing.fraction > 0.0;

  // The wing is kept apart from the sharp image and added after the blur:
  // it is the point-spread function's own, and added per row with that
  // row's on-fraction it is the light each row recorded during its
  // exposure. (The sharp image is blurred after its rows are scaled, which
  // mixes neighbouring rows' exposures. Along a steep halo that pulls the
  // stripes toward the core and read the bloom case's periods 0.3 % long
  // when the wing was blurred so too; done the physical way for the sharp
  // image as well, blur first, the disc path's frequency errors double,
  // grid median 0.16 -> 0.32 Hz, so that is left as it was.)
  if (winged) scratch.wing.assign(scratch.box.size(), 0.0f);
  scratch.row_fraction.assign(static_cast<std::size_t>(box.height_px), 0.0);
  for (int by = 0; by < box.height_px; ++by) {
    const int row = box.y_px + by;
    const double brightness =
        light.peak_dn * light_on_fraction(light, frame_time_s + row * cam.line_time_s, cam.exposure_s);
    if (brightness <= 0.0) continue;
    scratch.row_fraction[static_cast<std::size_t>(by)] = brightness;
    const CameraPose& pose = scratch.row_poses[static_cast<std::size_t>(row)];
    const Eigen::Matrix3d& r = pose.rotation;
    const double height_m = light.centre_m.z() - pose.translation_m.z();
    const double ox = pose.translation_m.x() - light.centre_m.x();
    const double oy = pose.translation_m.y() - light.centre_m.y();
    // The wing is centred where the disc's centre lands on the sensor (in
    // this row's pose) and sized by the disc's image: a disc parallel to
    // the sensor images as a disc of radius f r / depth.
    double wing_cx = 0.0, wing_cy = 0.0, wing_at_centre = 0.0;
    if (winged) {
      const Eigen::Vector3d c = r.transpose() * (light.centre_m - pose.translation_m);
      if (c.z() > 0.0) {
        wing_cx = c.x() / c.z();
        wing_cy = c.y() / c.z();
        wing_at_centre = psf_wing_dn(wing, 1.0, cam.fx_px * radius_m / c.z(), 0.0);
      }
    }
    const float* lut = tables_->normalized.data() +
                       2 * (static_cast<std::size_t>(row) * static_cast<std::size_t>(cam.width_px) +
                            static_cast<std::size_t>(box.x_px));
    float* dst = scratch.box.data() + static_cast<std::size_t>(by) * bw;
    for (std::size_t bx = 0; bx < bw; ++bx) {
      const double xn = lut[2 * bx], yn = lut[2 * bx + 1];
      // The pixel's ray in the map frame, p = t + s * R (xn, yn, 1), meets
      // the light's plane at s = height / dz; s is also the depth along the
      // optical axis, which sets how many metres one pixel spans there.
      const double dz = r(2, 0) * xn + r(2, 1) * yn + r(2, 2);
      if (dz <= 1e-9) continue;
      const double s = height_m / dz;
      if (s <= 0.0) continue;
      const double px = ox + s * (r(0, 0) * xn + r(0, 1) * yn + r(0, 2));
      const double py = oy + s * (r(1, 0) * xn + r(1, 1) * yn + r(1, 2));
      const double inv_ramp = 1.0 / (s * ramp_per_depth);
      double coverage;
      if (disc) {
        const double beyond_m = std::sqrt(px * px + py * py) - radius_m;
        coverage = std::clamp(0.5 - beyond_m * inv_ramp, 0.0, 1.0);
        if (light.halo && beyond_m > 0.0) {
          // The glow's angle from the outline: metres at depth s over s.
          const double angle_rad = beyond_m / s;
          coverage += (1.0 - coverage) * light.halo->fraction * std::exp(-angle_rad / light.halo->length_rad);
        }
        if (wing_at_centre > 0.0) {
          // The wing is the point-spread function's own (not blurred again);
          // what it spreads out is missing from the sharp image.
          const double r_px = std::hypot(cam.fx_px * (xn - wing_cx), cam.fy_px * (yn - wing_cy));
          scratch.wing[static_cast<std::size_t>(by) * bw + bx] =
              static_cast<float>(brightness * wing_at_centre * std::exp(-r_px / wing.length_px));
          coverage *= 1.0 - wing.fraction;
        }
      } else {
        const double a = cos_yaw * px + sin_yaw * py, b = -sin_yaw * px + cos_yaw * py;
        coverage = std::clamp(0.5 - (std::abs(a) - half_l) * inv_ramp, 0.0, 1.0) *
                   std::clamp(0.5 - (std::abs(b) - half_w) * inv_ramp, 0.0, 1.0);
      }
      dst[bx] = static_cast<float>(brightness * coverage);
    }
  }
  gaussian_blur(scratch.box, box.width_px, box.height_px, scene_.optics.blur_sigma_px, scratch.blur);

  const auto stride = static_cast<std::size_t>(cam.width_px);
  for (int by = 0; by < box.height_px; ++by) {
    float* sig = scratch.signal.data() + static_cast<std::size_t>(box.y_px + by) * stride + static_cast<std::size_t>(box.x_px);
    const float* src = scratch.box.data() + static_cast<std::size_t>(by) * bw;
    for (std::size_t bx = 0; bx < bw; ++bx) sig[bx] += src[bx];
    if (!winged || scratch.row_fraction[static_cast<std::size_t>(by)] <= 0.0) continue;
    const float* spread = scratch.wing.data() + static_cast<std::size_t>(by) * bw;
    for (std::size_t bx = 0; bx < bw; ++bx) sig[bx] += spread[bx];
  }
}

void SceneRenderer::finish_box(const Roi& box, std::uint64_t seed, RenderScratch& scratch, GrayImage& image) const {
  const OpticsParams& optics = scene_.optics;
  const auto stride = static_cast<std::size_t>(scene_.camera.width_px);
  const double read_var = optics.read_noise_dn * optics.read_noise_dn;
  const double background_dn = background_level_dn(optics);
  FastRandom rng(seed);
  std::uint64_t bits = 0;
  int bits_left = 0;
  for (int by = 0; by < box.height_px; ++by) {
    const std::size_t row_start = static_cast<std::size_t>(box.y_px + by) * stride + static_cast<std::size_t>(box.x_px);
    float* sig = scratch.signal.data() + row_start;
    const float* vig = tables_->vignette.data() + row_start;
    std::uint8_t* o = image.row(box.y_px + by) + box.x_px;
    for (int bx = 0; bx < box.width_px; ++bx) {
      // Pixels no light reached keep the background pass's value; zero also
      // marks pixels an overlapping box has already finished.
      if (sig[bx] <= 0.0f) continue;
      const double mean = static_cast<double>(vig[bx]) * (background_dn + static_cast<double>(sig[bx]));
      if (bits_left == 0) {
        bits = rng.next_u64();
        bits_left = 4;
      }
      const double n = static_cast<double>(tables_->normals[bits & (kNormalTableSize - 1)]);
      bits >>= 16;
      --bits_left;
      const double value = mean + std::sqrt(optics.gain_dn_per_electron * mean + read_var) * n;
      o[bx] = tables_->encoded() ? tables_->encode_dn(value)
                                 : static_cast<std::uint8_t>(std::clamp(std::round(value), 0.0, kMaxDn));
      sig[bx] = 0.0f;
    }
  }
}

}  // namespace vlp::sim
