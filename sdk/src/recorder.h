#pragma once
// Optional recording of everything the client sends, in the recording
// format (recording.json with camera and mount, frames.csv + images/ with
// each crop's roi offset, yaw.csv, odom.csv, slam.csv), through the
// recording module's RecordingWriter. Disk writes happen on the recorder's
// own thread: a slow SD card must not stall the frame or network threads.
// Its queue is bounded; what does not fit is dropped and counted.
// Thread-safe.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>
#include <variant>
#include <vector>

#include <vlp/client.h>

#include "recording/recording_writer.h"
#include "sdk/src/frame_pipeline.h"

namespace vlp::sdk::internal {

// Items waiting for the disk: about 10 s of 100 Hz yaw + 30 Hz frames.
inline constexpr std::size_t kMaxQueuedRecordItems = 2048;

class Recorder {
 public:
  // Creates the recording folder; fails if it already holds a recording.
  static Expected<std::unique_ptr<Recorder>> create(const ClientConfig& config);
  ~Recorder();  // close()
  // Writes what is queued, then closes the files; later records are
  // counted as errors. Idempotent.
  void close();

  void record_frame(std::int64_t t_ns, const std::vector<EncodedCrop>& crops);
  void record_yaw(const YawRow& row);
  void record_odom(const OdomRow& row);
  void record_slam(const PoseRow& row);
  // Items dropped (queue full) or that failed to write.
  std::uint64_t errors() const { return errors_.load(std::memory_order_relaxed); }

 private:
  struct FrameItem {
    std::int64_t t_ns = 0;
    std::vector<EncodedCrop> crops;
  };
  struct SlamItem {
    PoseRow row;
  };
  using Item = std::variant<FrameItem, YawRow, OdomRow, SlamItem>;

  explicit Recorder(RecordingWriter writer);
  void enqueue(Item item);
  void run();
  void write(Item& item);

  RecordingWriter writer_;  // recorder thread only
  std::uint64_t next_image_ = 0;
  std::atomic<std::uint64_t> errors_{0};

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Item> queue_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace vlp::sdk::internal
