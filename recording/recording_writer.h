#pragma once
// Writes a recording folder as a robot or the simulator produces it:
// recording.json and map.json at creation, then streams of rows, and images
// PNG-encoded under images/ with their frames.csv row. Rows are checked as
// the readers check them (values and time order), so a RecordingWriter
// cannot produce a recording read_recording rejects.

#include <filesystem>
#include <memory>
#include <optional>

#include "codec/png_codec.h"
#include "core/expected.h"
#include "core/image.h"
#include "core/led_map.h"
#include "recording/recording_types.h"

namespace vlp {

struct RecordingWriterOptions {
  int png_compression_level = kDefaultPngCompressionLevel;
  // If false, creating a writer in a folder that already holds a
  // recording.json fails instead of overwriting it.
  bool overwrite = false;
};

// Move-only (a moved-from writer may only be destroyed or assigned to). Not
// thread-safe: one thread writes, or callers lock.
class RecordingWriter {
 public:
  // Creates `dir` (and parents) and images/, writes recording.json and, if
  // given, map.json, and opens frames.csv. Other CSVs are created on their
  // first row, so absent streams stay absent files.
  static Expected<RecordingWriter> create(const std::filesystem::path& dir, const RecordingMeta& meta,
                                          const std::optional<LedMap>& map = std::nullopt,
                                          const RecordingWriterOptions& options = {});

  RecordingWriter(RecordingWriter&&) noexcept;
  RecordingWriter& operator=(RecordingWriter&&) noexcept;
  ~RecordingWriter();  // closes, ignoring errors: call close() to see them

  // Encodes `image` to images/NNNNNN.png and appends its frames.csv row.
  // The image and its offset must fit the sensor of recording.json.
  Status write_frame(TimeNs t_ns, const GrayImageView& image, int roi_x = 0, int roi_y = 0);
  // Appends a frames.csv row for an image the caller stored itself.
  Status append_frame(const FrameRow& row);
  Status append_yaw(const YawRow& row);
  Status append_odom(const OdomRow& row);
  Status append_slam(const PoseRow& row);
  Status append_truth(const PoseRow& row);

  Status flush();
  // Flushes and closes every file; further appends fail.
  Status close();

  const std::filesystem::path& dir() const;
  std::size_t frames_written() const;

 private:
  struct Impl;
  explicit RecordingWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vlp
