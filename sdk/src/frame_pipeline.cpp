#include "sdk/src/frame_pipeline.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "codec/png_codec.h"
#include "codec/zstd_gray8.h"
#include "proto/encode_message.h"

namespace vlp::sdk::internal {

namespace {

RoiExtractorConfig extractor_config(const RoiExtractionOptions& options) {
  RoiExtractorConfig config;
  config.decimation = options.decimation;
  config.min_threshold = static_cast<std::uint8_t>(options.min_threshold);
  config.relative_threshold = options.relative_threshold;
  config.min_contrast = options.min_contrast;
  config.max_rois = options.max_rois;
  config.margin_px = options.margin_px;
  config.tracking_window_px = options.tracking_window_px;
  return config;
}

}  // namespace

FramePipeline::FramePipeline(const ClientConfig& config, const ServerLimits& limits,
                             FramePipelineCounters& counters, FrameSink frame_sink, RecordSink record_sink)
    : camera_(config.camera),
      encoding_(config.roi.crop_encoding),
      png_level_(config.roi.png_compression_level),
      zstd_level_(config.roi.zstd_compression_level),
      limits_(limits),
      counters_(counters),
      frame_sink_(std::move(frame_sink)),
      record_sink_(std::move(record_sink)),
      extractor_(extractor_config(config.roi)),
      queue_(config.max_queued_frames) {}

FramePipeline::~FramePipeline() { stop(); }

void FramePipeline::start() {
  std::lock_guard lock(mutex_);
  if (thread_.joinable() || stopping_) return;
  thread_ = std::thread([this] { run(); });
}

void FramePipeline::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    queue_.clear();
  }
  wake_.notify_all();
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

std::vector<std::uint8_t> FramePipeline::take_buffer(std::size_t bytes) {
  std::vector<std::uint8_t> buffer;
  {
    std::lock_guard lock(mutex_);
    if (!spare_.empty()) {
      buffer = std::move(spare_.back());
      spare_.pop_back();
    }
  }
  buffer.resize(bytes);
  return buffer;
}

void FramePipeline::recycle(std::vector<std::uint8_t>&& buffer) {
  std::lock_guard lock(mutex_);
  if (spare_.size() < kMaxSpareFrameBuffers && buffer.capacity() > 0) spare_.push_back(std::move(buffer));
}

void FramePipeline::submit(FrameJob job) {
  std::optional<FrameJob> dropped;
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    dropped = queue_.push(std::move(job));
  }
  wake_.notify_one();
  if (dropped) {
    counters_.dropped.fetch_add(1, std::memory_order_relaxed);
    if (dropped->full_frame) recycle(std::move(dropped->pixels));
  }
}

std::uint32_t FramePipeline::queued() const {
  std::lock_guard lock(mutex_);
  return static_cast<std::uint32_t>(queue_.size());
}

void FramePipeline::run() {
  for (;;) {
    FrameJob job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      job = std::move(*queue_.pop());
    }
    process(job);
    if (job.full_frame) recycle(std::move(job.pixels));
  }
}

void FramePipeline::process(FrameJob& job) {
  std::vector<OwnedCrop> found;
  std::vector<OwnedCrop>* crops = &job.crops;
  if (job.full_frame) {
    const GrayImageView frame{job.pixels.data(), job.width_px, job.height_px, job.width_px};
    // With its time: after a gap in the stream (frames dropped on board, a
    // paused camera) the extractor searches the whole frame again.
    for (const Roi& roi : extractor_.extract(frame, job.t_ns)) {
      OwnedCrop crop{roi.x_px, roi.y_px, roi.width_px, roi.height_px, {}};
      crop.pixels.resize(static_cast<std::size_t>(roi.width_px) * static_cast<std::size_t>(roi.height_px));
      const GrayImageView view = frame.crop(roi.x_px, roi.y_px, roi.width_px, roi.height_px);
      for (int y = 0; y < roi.height_px; ++y) {
        std::copy_n(view.row(y), roi.width_px,
                    crop.pixels.begin() + static_cast<std::ptrdiff_t>(y) * roi.width_px);
      }
      found.push_back(std::move(crop));
    }
    crops = &found;
  }

  const std::uint32_t max_crops = limits_.max_crops_per_frame.load(std::memory_order_relaxed);
  const std::uint32_t max_pixels = limits_.max_crop_pixels.load(std::memory_order_relaxed);
  vlp::v1::Frame frame;
  frame.set_frame_id(job.frame_id);
  frame.set_t_ns(job.t_ns);
  frame.set_sensor_width_px(static_cast<std::uint32_t>(camera_.width_px));
  frame.set_sensor_height_px(static_cast<std::uint32_t>(camera_.height_px));
  std::vector<EncodedCrop> encoded;
  for (const OwnedCrop& crop : *crops) {
    const std::uint64_t pixels = static_cast<std::uint64_t>(crop.width_px) * static_cast<std::uint64_t>(crop.height_px);
    // Crops come largest first from the extractor; past the server's count
    // the smallest are the ones left out.
    if ((max_pixels != 0 && pixels > max_pixels) || (max_crops != 0 && frame.crops_size() >= static_cast<int>(max_crops))) {
      counters_.crops_skipped.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    const GrayImageView view{crop.pixels.data(), crop.width_px, crop.height_px, crop.width_px};
    const bool zstd = encoding_ == CropEncoding::kGray8SubZstd;
    auto wire = zstd ? encode_zstd_gray8(view, zstd_level_) : encode_png_gray8(view, png_level_);
    if (!wire.ok()) {
      counters_.encode_errors.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    auto* out = frame.add_crops();
    out->set_roi_x(crop.roi_x_px);
    out->set_roi_y(crop.roi_y_px);
    out->set_width_px(static_cast<std::uint32_t>(crop.width_px));
    out->set_height_px(static_cast<std::uint32_t>(crop.height_px));
    out->set_encoding(zstd ? vlp::v1::IMAGE_ENCODING_GRAY8_SUB_ZSTD : vlp::v1::IMAGE_ENCODING_PNG);
    out->set_data(wire->data(), wire->size());
    if (record_sink_) {
      // The recording format stores PNG (../shared/recording-format.md).
      auto png = zstd ? encode_png_gray8(view, png_level_) : std::move(wire);
      if (png.ok()) {
        encoded.push_back(EncodedCrop{crop.roi_x_px, crop.roi_y_px, crop.width_px, crop.height_px, std::move(*png)});
      } else {
        counters_.encode_errors.fetch_add(1, std::memory_order_relaxed);
      }
    }
  }

  auto bytes = proto::encode_message(proto::MessageType::kFrame, frame,
                              limits_.max_message_bytes.load(std::memory_order_relaxed));
  if (!bytes.ok()) {
    // Too large for the session even after the crop limits: nothing to send.
    counters_.encode_errors.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if (record_sink_ && !encoded.empty()) record_sink_(job.t_ns, encoded);
  OutgoingMessage message{OutboxLane::kFrames, proto::MessageType::kFrame, std::move(*bytes),
                          static_cast<std::uint32_t>(frame.crops_size()), job.t_ns};
  // The server matches yaw at each light's exposure; a frame without crops
  // needs no yaw at all.
  message.lights_exposed_by_ns = job.t_ns;
  message.frame_id = job.frame_id;
  if (frame.crops_size() > 0) {
    std::uint32_t lowest_row = 0;
    for (const auto& crop : frame.crops()) lowest_row = std::max(lowest_row, crop.roi_y() + crop.height_px() - 1);
    message.lights_exposed_by_ns += std::llround((lowest_row * camera_.line_time_s + camera_.exposure_s) * 1e9);
  }
  frame_sink_(std::move(message));
}

}  // namespace vlp::sdk::internal
