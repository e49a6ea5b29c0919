#include "sdk/src/recorder.h"

#include <cstdio>
#include <fstream>
#include <string>

#include "sdk/src/wire_messages.h"

namespace vlp::sdk::internal {

Expected<std::unique_ptr<Recorder>> Recorder::create(const ClientConfig& config) {
  RecordingMeta meta;
  meta.building = config.building;
  meta.camera = to_core(config.camera);
  meta.mount = to_core(config.mount);
  meta.extra["recorded_by"] = "vlp_sdk";
  meta.extra["robot_id"] = config.robot_id;
  RecordingWriterOptions options;
  options.png_compression_level = config.roi.png_compression_level;
  options.overwrite = false;  // never destroy an earlier recording
  auto writer = RecordingWriter::create(config.recording_dir, meta, std::nullopt, options);
  if (!writer.ok()) return writer.error();
  return std::unique_ptr<Recorder>(new Recorder(std::move(*writer)));
}

Recorder::Recorder(RecordingWriter writer) : writer_(std::move(writer)) {
  thread_ = std::thread([this] { run(); });
}

Recorder::~Recorder() { close(); }

void Recorder::close() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (!writer_.close().ok()) errors_.fetch_add(1, std::memory_order_relaxed);
}

void Recorder::record_frame(std::int64_t t_ns, const std::vector<EncodedCrop>& crops) {
  enqueue(FrameItem{t_ns, crops});
}
void Recorder::record_yaw(const YawRow& row) { enqueue(row); }
void Recorder::record_odom(const OdomRow& row) { enqueue(row); }
void Recorder::record_slam(const PoseRow& row) { enqueue(SlamItem{row}); }

void Recorder::enqueue(Item item) {
  {
    std::lock_guard lock(mutex_);
    // Dropping the newest keeps what is on disk a contiguous prefix of each stream.
    if (stopping_ || queue_.size() >= kMaxQueuedRecordItems) {
      errors_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    queue_.push_back(std::move(item));
  }
  wake_.notify_one();
}

void Recorder::run() {
  for (;;) {
    Item item;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      // On stop, write what is queued: a recording should end where the robot stopped.
      if (queue_.empty()) return;
      item = std::move(queue_.front());
      queue_.pop_front();
    }
    write(item);
  }
}

void Recorder::write(Item& item) {
  Status status;
  if (auto* frame = std::get_if<FrameItem>(&item)) {
    for (const EncodedCrop& crop : frame->crops) {
      char name[32];
      std::snprintf(name, sizeof name, "images/%06llu.png", static_cast<unsigned long long>(next_image_++));
      std::ofstream out(writer_.dir() / name, std::ios::binary | std::ios::trunc);
      out.write(reinterpret_cast<const char*>(crop.png.data()), static_cast<std::streamsize>(crop.png.size()));
      if (!out) {
        errors_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      out.close();
      status = writer_.append_frame(FrameRow{frame->t_ns, name, crop.roi_x_px, crop.roi_y_px});
      if (!status.ok()) errors_.fetch_add(1, std::memory_order_relaxed);
    }
    return;
  }
  if (auto* yaw = std::get_if<YawRow>(&item)) {
    status = writer_.append_yaw(*yaw);
  } else if (auto* odom = std::get_if<OdomRow>(&item)) {
    status = writer_.append_odom(*odom);
  } else if (auto* slam = std::get_if<SlamItem>(&item)) {
    status = writer_.append_slam(slam->row);
  }
  if (!status.ok()) errors_.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace vlp::sdk::internal
