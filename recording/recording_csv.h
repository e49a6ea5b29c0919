#pragma once
// Readers and writers for each CSV of the recording format. Readers check
// every value (integers for t_ns, finite numbers, known enum strings, roi
// offsets >= 0, image paths inside the recording) and the ordering rules:
// frames.csv, detections.csv and positions.csv non-decreasing in t_ns (crops
// and detections of one frame share its time; a tool may report two sources
// for one instant), every other file strictly increasing. Writers apply the
// same checks to each row, so what they write reads back.

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/expected.h"
#include "recording/csv_writer.h"
#include "recording/recording_types.h"

namespace vlp {

inline constexpr std::size_t kMaxLedIdsPerPosition = 256;
inline constexpr double kMaxAbsCoordinateM = 1e6;   // odometry may drift beyond the map's 1e5
inline constexpr double kMaxAbsPixel = 1e6;

// Parsers take the file's text and a name for messages (usually its path).
Expected<std::vector<FrameRow>> parse_frames_csv(std::string_view text, std::string_view source_name);
Expected<std::vector<YawRow>> parse_yaw_csv(std::string_view text, std::string_view source_name);
Expected<std::vector<OdomRow>> parse_odom_csv(std::string_view text, std::string_view source_name);
// slam.csv and truth.csv
Expected<std::vector<PoseRow>> parse_pose_csv(std::string_view text, std::string_view source_name);
Expected<std::vector<PositionRow>> parse_positions_csv(std::string_view text, std::string_view source_name);
Expected<std::vector<DetectionRow>> parse_detections_csv(std::string_view text, std::string_view source_name);

// The same, reading the file first (size checked against kMaxCsvFileBytes).
Expected<std::vector<FrameRow>> read_frames_csv(const std::filesystem::path& path);
Expected<std::vector<YawRow>> read_yaw_csv(const std::filesystem::path& path);
Expected<std::vector<OdomRow>> read_odom_csv(const std::filesystem::path& path);
Expected<std::vector<PoseRow>> read_pose_csv(const std::filesystem::path& path);
Expected<std::vector<PositionRow>> read_positions_csv(const std::filesystem::path& path);
Expected<std::vector<DetectionRow>> read_detections_csv(const std::filesystem::path& path);

// Streams rows of one type into one file, checking each row and its order
// against the previous one. Row is FrameRow, YawRow, OdomRow, PoseRow,
// PositionRow or DetectionRow. Move-only; not thread-safe.
template <typename Row>
class CsvRowWriter {
 public:
  static Expected<CsvRowWriter> create(const std::filesystem::path& path);

  Status append(const Row& row);
  Status flush() { return file_.flush(); }
  Status close() { return file_.close(); }
  std::size_t rows() const { return rows_; }
  TimeNs last_t_ns() const { return last_t_ns_; }  // of the last row appended, if rows() > 0
  const std::filesystem::path& path() const { return file_.path(); }

 private:
  explicit CsvRowWriter(CsvFileWriter file) : file_(std::move(file)) {}
  CsvFileWriter file_;
  std::size_t rows_ = 0;
  TimeNs last_t_ns_ = 0;
  std::string line_;  // reused buffer
};

using FramesCsvWriter = CsvRowWriter<FrameRow>;
using YawCsvWriter = CsvRowWriter<YawRow>;
using OdomCsvWriter = CsvRowWriter<OdomRow>;
using PoseCsvWriter = CsvRowWriter<PoseRow>;  // slam.csv, truth.csv
using PositionsCsvWriter = CsvRowWriter<PositionRow>;
using DetectionsCsvWriter = CsvRowWriter<DetectionRow>;

extern template class CsvRowWriter<FrameRow>;
extern template class CsvRowWriter<YawRow>;
extern template class CsvRowWriter<OdomRow>;
extern template class CsvRowWriter<PoseRow>;
extern template class CsvRowWriter<PositionRow>;
extern template class CsvRowWriter<DetectionRow>;

// Whole files at once (replay's outputs, tests): create, append all, close.
Status write_frames_csv(const std::filesystem::path& path, std::span<const FrameRow> rows);
Status write_yaw_csv(const std::filesystem::path& path, std::span<const YawRow> rows);
Status write_odom_csv(const std::filesystem::path& path, std::span<const OdomRow> rows);
Status write_pose_csv(const std::filesystem::path& path, std::span<const PoseRow> rows);
Status write_positions_csv(const std::filesystem::path& path, std::span<const PositionRow> rows);
// Why the writer would refuse this row (a value out of its range, naming the
// field), or Ok: tools drop and count such a row instead of losing the file.
Status check_output_row(const PositionRow& row);
Status check_output_row(const DetectionRow& row);
Status write_detections_csv(const std::filesystem::path& path, std::span<const DetectionRow> rows);

}  // namespace vlp
