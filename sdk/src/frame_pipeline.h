#pragma once
// The frame thread: takes the frames firmware handed to send_frame or
// send_crops, finds the LEDs of full frames with the core RoiExtractor (on
// board, so only the small crops cross the network), PNG-compresses the
// crops and hands one encoded Frame message per camera frame on. Runs on its
// own thread so neither the caller nor the network thread pays for it.
// Thread-safe: submit from any thread.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <vlp/client.h>

#include "core/roi_extractor.h"
#include "core/drop_oldest_queue.h"
#include "sdk/src/outbox.h"

namespace vlp::sdk::internal {

// Buffers kept for reuse so a steady stream of frames allocates nothing.
inline constexpr std::size_t kMaxSpareFrameBuffers = 8;

struct OwnedCrop {
  int roi_x_px = 0;
  int roi_y_px = 0;
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> pixels;  // packed, width_px * height_px
};

struct FrameJob {
  std::uint64_t frame_id = 0;
  std::int64_t t_ns = 0;
  bool full_frame = false;
  int width_px = 0;  // full_frame: the frame's size
  int height_px = 0;
  std::vector<std::uint8_t> pixels;  // full_frame: packed pixels
  std::vector<OwnedCrop> crops;      // otherwise: the robot's crops
};

struct EncodedCrop {
  int roi_x_px = 0;
  int roi_y_px = 0;
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> png;  // recordings store PNG whatever the wire carries
};

// The session limits the server announced; the pipeline keeps frames
// within them instead of having the server refuse them.
struct ServerLimits {
  std::atomic<std::uint32_t> max_message_bytes{proto::kDefaultMaxBodyBytes};
  std::atomic<std::uint32_t> max_crop_pixels{0};      // 0: no limit
  std::atomic<std::uint32_t> max_crops_per_frame{0};  // 0: no limit
};

struct FramePipelineCounters {
  std::atomic<std::uint64_t> dropped{0};        // oldest dropped from the input queue
  std::atomic<std::uint64_t> crops_skipped{0};  // over the server's limits
  std::atomic<std::uint64_t> encode_errors{0};
};

class FramePipeline {
 public:
  using FrameSink = std::function<void(OutgoingMessage)>;
  using RecordSink = std::function<void(std::int64_t t_ns, const std::vector<EncodedCrop>& crops)>;

  FramePipeline(const ClientConfig& config, const ServerLimits& limits, FramePipelineCounters& counters,
                FrameSink frame_sink, RecordSink record_sink);
  ~FramePipeline();  // stop()

  void start();
  void stop();

  // A buffer to copy a frame into (reused when possible).
  std::vector<std::uint8_t> take_buffer(std::size_t bytes);
  // Queues the job; the oldest is dropped (and counted) when full.
  void submit(FrameJob job);
  std::uint32_t queued() const;

 private:
  void run();
  void process(FrameJob& job);
  void recycle(std::vector<std::uint8_t>&& buffer);

  const CameraIntrinsics camera_;
  const CropEncoding encoding_;
  const int png_level_;
  const int zstd_level_;
  const ServerLimits& limits_;
  FramePipelineCounters& counters_;
  FrameSink frame_sink_;
  RecordSink record_sink_;
  RoiExtractor extractor_;  // frame thread only

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  DropOldestQueue<FrameJob> queue_;
  std::vector<std::vector<std::uint8_t>> spare_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace vlp::sdk::internal
