// validate(ClientConfig): every field against its range, before any thread
// starts, so a bad config fails start() with a message naming the field.
#include <cmath>
#include <string>

#include <vlp/client.h>

#include "core/camera_model.h"
#include "sdk/src/network_link.h"
#include "sdk/src/wire_messages.h"

namespace vlp::sdk {

namespace {

Result fail(Result result, std::string text, std::string* message) {
  if (message != nullptr) *message = std::move(text);
  return result;
}

}  // namespace

Result validate(const ClientConfig& config, std::string* message) {
  if (config.endpoints.empty()) return fail(Result::kInvalidArgument, "endpoints: none given", message);
  if (config.endpoints.size() > kMaxEndpoints) {
    return fail(Result::kInvalidArgument,
                "endpoints: " + std::to_string(config.endpoints.size()) + " exceeds " + std::to_string(kMaxEndpoints),
                message);
  }
  for (const std::string& endpoint : config.endpoints) {
    if (!internal::parse_endpoint(endpoint)) {
      return fail(Result::kInvalidArgument, "endpoints: \"" + endpoint + "\" is not host:port", message);
    }
  }
  const TlsOptions& tls = config.tls;
  if (tls.plaintext) {
    if (!tls.ca_file.empty() || !tls.server_name.empty() || !tls.certificate_file.empty() ||
        !tls.private_key_file.empty()) {
      return fail(Result::kInvalidArgument, "tls: plaintext is set together with TLS files or a server name; choose one",
                  message);
    }
  } else {
    if (tls.ca_file.empty()) {
      return fail(Result::kInvalidArgument,
                  "tls.ca_file: empty; the server's certificate is verified against this CA file (or set "
                  "tls.plaintext for a server configured with transport \"plain\")",
                  message);
    }
    if (tls.server_name.size() > kMaxServerNameBytes) {
      return fail(Result::kInvalidArgument,
                  "tls.server_name: " + std::to_string(tls.server_name.size()) + " bytes exceeds " +
                      std::to_string(kMaxServerNameBytes),
                  message);
    }
    if (tls.certificate_file.empty() != tls.private_key_file.empty()) {
      return fail(Result::kInvalidArgument, "tls.certificate_file and tls.private_key_file: give both or neither",
                  message);
    }
  }
  if (config.robot_id.empty()) return fail(Result::kInvalidArgument, "robot_id: empty", message);
  if (config.building.empty()) return fail(Result::kInvalidArgument, "building: empty", message);
  if (Status camera = vlp::validate(internal::to_core(config.camera)); !camera.ok()) {
    return fail(Result::kInvalidCamera, "camera: " + camera.error().message, message);
  }
  if (Status mount = vlp::validate(internal::to_core(config.mount)); !mount.ok()) {
    return fail(Result::kInvalidArgument, "mount: " + mount.error().message, message);
  }
  if (config.floor_z_m && !std::isfinite(*config.floor_z_m)) {
    return fail(Result::kInvalidArgument, "floor_z_m: not finite", message);
  }
  if (config.max_queued_frames < 1 || config.max_queued_frames > kMaxQueuedFramesLimit) {
    return fail(Result::kInvalidArgument,
                "max_queued_frames: " + std::to_string(config.max_queued_frames) + " outside 1.." +
                    std::to_string(kMaxQueuedFramesLimit),
                message);
  }
  if (config.max_buffered_samples > kMaxBufferedSamplesLimit) {
    return fail(Result::kInvalidArgument,
                "max_buffered_samples: " + std::to_string(config.max_buffered_samples) + " exceeds " +
                    std::to_string(kMaxBufferedSamplesLimit),
                message);
  }
  if (config.sample_hold.count() < 0 || config.sample_hold > kMaxSampleHoldLimit) {
    return fail(Result::kInvalidArgument,
                "sample_hold: " + std::to_string(config.sample_hold.count()) + " ms outside 0.." +
                    std::to_string(kMaxSampleHoldLimit.count()) + " ms",
                message);
  }
  if (config.reconnect_backoff_min.count() < 1 || config.reconnect_backoff_max < config.reconnect_backoff_min) {
    return fail(Result::kInvalidArgument, "reconnect_backoff_min/max: need 1 ms <= min <= max", message);
  }
  if (config.connect_timeout.count() < 1 || config.ping_interval.count() < 1 ||
      config.receive_timeout <= config.ping_interval) {
    return fail(Result::kInvalidArgument,
                "connect_timeout, ping_interval: need >= 1 ms; receive_timeout: need > ping_interval", message);
  }
  const RoiExtractionOptions& roi = config.roi;
  if (roi.decimation < 1 || roi.decimation > 16) return fail(Result::kInvalidArgument, "roi.decimation: outside 1..16", message);
  if (roi.min_threshold < 0 || roi.min_threshold > 255) {
    return fail(Result::kInvalidArgument, "roi.min_threshold: outside 0..255", message);
  }
  if (!(roi.relative_threshold >= 0.0 && roi.relative_threshold <= 1.0)) {
    return fail(Result::kInvalidArgument, "roi.relative_threshold: outside 0..1", message);
  }
  if (roi.min_contrast < 0 || roi.min_contrast > 255) {
    return fail(Result::kInvalidArgument, "roi.min_contrast: outside 0..255", message);
  }
  if (roi.max_rois < 1 || roi.max_rois > static_cast<int>(kMaxCropsPerFrame)) {
    return fail(Result::kInvalidArgument, "roi.max_rois: outside 1..32", message);
  }
  if (roi.margin_px < 0 || roi.tracking_window_px < 0) {
    return fail(Result::kInvalidArgument, "roi.margin_px, roi.tracking_window_px: negative", message);
  }
  if (roi.png_compression_level < 0 || roi.png_compression_level > 9) {
    return fail(Result::kInvalidArgument, "roi.png_compression_level: outside 0..9", message);
  }
  if (roi.crop_encoding != CropEncoding::kPng && roi.crop_encoding != CropEncoding::kGray8SubZstd) {
    return fail(Result::kInvalidArgument, "roi.crop_encoding: not a CropEncoding", message);
  }
  if (roi.zstd_compression_level < 1 || roi.zstd_compression_level > 19) {
    return fail(Result::kInvalidArgument, "roi.zstd_compression_level: outside 1..19", message);
  }
  return Result::kOk;
}

}  // namespace vlp::sdk
