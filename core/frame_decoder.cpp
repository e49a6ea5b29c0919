#include "core/frame_decoder.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace vlp {
namespace {

// Which of two sightings of one light to keep: a complete, modulated disc
// over one the crop edge cut, then the more confident.
int completeness_rank(LightKind kind) {
  switch (kind) {
    case LightKind::kModulated: return 3;
    case LightKind::kUnmodulated: return 2;
    case LightKind::kTooSmall: return 1;
    case LightKind::kCutOff: return 0;
  }
  return 0;
}

bool better(const DecodedLight& a, const DecodedLight& b) {
  const int ra = completeness_rank(a.detection.kind), rb = completeness_rank(b.detection.kind);
  if (ra != rb) return ra > rb;
  return a.detection.confidence > b.detection.confidence;
}

bool same_light(const Detection& a, const Detection& b, double fraction) {
  const double d = std::hypot(a.u_px - b.u_px, a.v_px - b.v_px);
  return d < fraction * std::max(a.diameter_px, b.diameter_px);
}

}  // namespace

FrameObservation assemble_frame(FrameLights frame, const CameraModel& camera, const LedMap* map,
                                const LightAssemblyConfig& config, const std::optional<PositionHint>& hint) {
  const TimeNs t_ns = frame.t_ns;
  std::vector<DecodedLight>& lights = frame.lights;
  // Best sightings first, so each light keeps its best one.
  std::stable_sort(lights.begin(), lights.end(), better);
  std::vector<DecodedLight> kept;
  kept.reserve(std::min(lights.size(), kMaxLightsPerFrame));
  for (DecodedLight& l : lights) {
    const bool duplicate = std::any_of(kept.begin(), kept.end(), [&](const DecodedLight& k) {
      return same_light(k.detection, l.detection, config.duplicate_distance_fraction);
    });
    if (duplicate) continue;
    if (kept.size() >= kMaxLightsPerFrame) break;
    kept.push_back(std::move(l));
  }

  for (DecodedLight& l : kept) {
    l.detection.led_id.reset();
    l.id_outcome = IdOutcome::kNoMatch;
    l.exposure_t_ns = t_ns + s_to_ns(camera.row_mid_exposure_s(l.detection.v_px));
    if (map == nullptr || l.detection.kind != LightKind::kModulated) continue;
    const IdMatch m = identify(l.detection.frequency_hz, l.detection.frequency_sigma_hz, *map, config.identifier, hint);
    l.id_outcome = m.outcome;
    if (m.outcome == IdOutcome::kMatched) l.detection.led_id = m.led_id;
  }
  // Two distinct lights cannot be one LED: one of them is misread, and we
  // cannot tell which, so neither keeps the id.
  for (std::size_t i = 0; i < kept.size(); ++i) {
    if (!kept[i].detection.led_id) continue;
    bool clash = false;
    for (std::size_t j = i + 1; j < kept.size(); ++j) {
      if (kept[j].detection.led_id == kept[i].detection.led_id) {
        kept[j].detection.led_id.reset();
        kept[j].id_outcome = IdOutcome::kAmbiguous;
        clash = true;
      }
    }
    if (clash) {
      kept[i].detection.led_id.reset();
      kept[i].id_outcome = IdOutcome::kAmbiguous;
    }
  }
  // Row order: the order the sensor saw them in.
  std::sort(kept.begin(), kept.end(),
            [](const DecodedLight& a, const DecodedLight& b) { return a.detection.v_px < b.detection.v_px; });
  return FrameObservation{t_ns, std::move(kept), std::move(frame.crop_errors)};
}

Expected<FrameLights> decode_lights(const FrameCrops& frame, const CameraModel& camera,
                                    const StripeDecoderConfig& config) {
  if (frame.crops.size() > kMaxCropsPerFrame)
    return make_error(ErrorCode::kLimitExceeded, "frame at t_ns " + std::to_string(frame.t_ns) + " has " +
                                                     std::to_string(frame.crops.size()) + " crops, more than " +
                                                     std::to_string(kMaxCropsPerFrame));
  if (Status s = validate(camera); !s) return s.error();

  FrameLights out;
  out.t_ns = frame.t_ns;
  for (std::size_t i = 0; i < frame.crops.size(); ++i) {
    const FrameCrop& crop = frame.crops[i];
    auto found = decode_crop(crop.pixels, crop.roi, camera, config);
    if (!found) {
      out.crop_errors.push_back(CropError{i, found.error()});
      continue;
    }
    for (Detection& d : *found) {
      // Bounded by kMaxCropsPerFrame * kMaxLightsPerCrop before merging.
      out.lights.push_back(DecodedLight{std::move(d), IdOutcome::kNoMatch, 0, i});
    }
  }
  return out;
}

Expected<FrameObservation> decode_frame(const FrameCrops& frame, const CameraModel& camera, const LedMap* map,
                                        const FrameDecoderConfig& config, const std::optional<PositionHint>& hint) {
  auto lights = decode_lights(frame, camera, config.decoder);
  if (!lights) return lights.error();
  return assemble_frame(std::move(*lights), camera, map, config.assembly, hint);
}

}  // namespace vlp
