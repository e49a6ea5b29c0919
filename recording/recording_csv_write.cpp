// Writers for each CSV of the recording format (recording_csv.h).
#include "recording/recording_csv.h"
#include "recording/row_checks.h"

namespace vlp {
namespace {

// Header and row text of each file; the column names are the format's.
template <typename Row>
struct RowFormat;

template <>
struct RowFormat<FrameRow> {
  static constexpr std::string_view kHeader = "t_ns,image,roi_x,roi_y";
  static void format(std::string& out, const FrameRow& row) {
    append_int(out, row.t_ns);
    out += ',';
    append_text_field(out, row.image);
    out += ',';
    append_int(out, row.roi_x);
    out += ',';
    append_int(out, row.roi_y);
  }
};

template <>
struct RowFormat<YawRow> {
  static constexpr std::string_view kHeader = "t_ns,yaw_rad,source";
  static void format(std::string& out, const YawRow& row) {
    append_int(out, row.t_ns);
    out += ',';
    append_general(out, row.yaw_rad, kAngleDigits);
    out += ',';
    out += to_string(row.source);
  }
};

template <>
struct RowFormat<OdomRow> {
  static constexpr std::string_view kHeader = "t_ns,x,y,yaw,vx,wz";
  static void format(std::string& out, const OdomRow& row) {
    append_int(out, row.t_ns);
    out += ',';
    append_fixed(out, row.x_m, kMetreDecimals);
    out += ',';
    append_fixed(out, row.y_m, kMetreDecimals);
    out += ',';
    append_general(out, row.yaw_rad, kAngleDigits);
    out += ',';
    append_fixed(out, row.vx_mps, kMetreDecimals);
    out += ',';
    append_general(out, row.wz_radps, kAngleDigits);
  }
};

template <>
struct RowFormat<PoseRow> {
  static constexpr std::string_view kHeader = "t_ns,x,y,z,yaw";
  static void format(std::string& out, const PoseRow& row) {
    append_int(out, row.t_ns);
    out += ',';
    append_fixed(out, row.x_m, kMetreDecimals);
    out += ',';
    append_fixed(out, row.y_m, kMetreDecimals);
    out += ',';
    append_fixed(out, row.z_m, kMetreDecimals);
    out += ',';
    append_general(out, row.yaw_rad, kAngleDigits);
  }
};

template <>
struct RowFormat<PositionRow> {
  static constexpr std::string_view kHeader = "t_ns,x,y,z,yaw,source,led_ids";
  static void format(std::string& out, const PositionRow& row) {
    append_int(out, row.t_ns);
    out += ',';
    append_fixed(out, row.x_m, kMetreDecimals);
    out += ',';
    append_fixed(out, row.y_m, kMetreDecimals);
    out += ',';
    append_fixed(out, row.z_m, kMetreDecimals);
    out += ',';
    append_general(out, row.yaw_rad, kAngleDigits);
    out += ',';
    out += to_string(row.source);
    out += ',';
    for (std::size_t i = 0; i < row.led_ids.size(); ++i) {
      if (i != 0) out += ';';
      append_int(out, row.led_ids[i]);
    }
  }
};

template <>
struct RowFormat<DetectionRow> {
  static constexpr std::string_view kHeader = "t_ns,image,led_id,frequency_hz,u,v,diameter_px";
  static void format(std::string& out, const DetectionRow& row) {
    append_int(out, row.t_ns);
    out += ',';
    append_text_field(out, row.image);
    out += ',';
    if (row.led_id) append_int(out, *row.led_id);
    out += ',';
    append_general(out, row.frequency_hz, kFrequencyDigits);
    out += ',';
    append_fixed(out, row.u_px, kPixelDecimals);
    out += ',';
    append_fixed(out, row.v_px, kPixelDecimals);
    out += ',';
    append_fixed(out, row.diameter_px, kPixelDecimals);
  }
};

template <typename Row>
Status write_all(const std::filesystem::path& path, std::span<const Row> rows) {
  auto writer = CsvRowWriter<Row>::create(path);
  if (!writer) return writer.error();
  for (const Row& row : rows) {
    if (Status s = writer->append(row); !s) return s;
  }
  return writer->close();
}

}  // namespace

template <typename Row>
Expected<CsvRowWriter<Row>> CsvRowWriter<Row>::create(const std::filesystem::path& path) {
  auto file = CsvFileWriter::create(path, RowFormat<Row>::kHeader);
  if (!file) return file.error();
  return CsvRowWriter(std::move(*file));
}

template <typename Row>
Status CsvRowWriter<Row>::append(const Row& row) {
  // Named by the line it would have taken (the header is line 1).
  const auto where = [&](std::string_view field) {
    return path().string() + " line " + std::to_string(rows_ + 2) + ", field " + std::string(field) + ": ";
  };
  if (auto problem = check_row(row)) {
    return make_error(ErrorCode::kInvalidArgument, where(problem->field) + problem->what);
  }
  if (rows_ != 0) {
    if (auto problem = time_order_problem(last_t_ns_, row.t_ns, kStrictlyIncreasingTime<Row>)) {
      return make_error(ErrorCode::kOutOfOrder, where("t_ns") + *problem);
    }
  }
  line_.clear();
  RowFormat<Row>::format(line_, row);
  if (Status s = file_.append_line(line_); !s) return s;
  last_t_ns_ = row.t_ns;
  ++rows_;
  return Status::Ok();
}

template class CsvRowWriter<FrameRow>;
template class CsvRowWriter<YawRow>;
template class CsvRowWriter<OdomRow>;
template class CsvRowWriter<PoseRow>;
template class CsvRowWriter<PositionRow>;
template class CsvRowWriter<DetectionRow>;

Status write_frames_csv(const std::filesystem::path& path, std::span<const FrameRow> rows) {
  return write_all(path, rows);
}
Status write_yaw_csv(const std::filesystem::path& path, std::span<const YawRow> rows) { return write_all(path, rows); }
Status write_odom_csv(const std::filesystem::path& path, std::span<const OdomRow> rows) {
  return write_all(path, rows);
}
Status write_pose_csv(const std::filesystem::path& path, std::span<const PoseRow> rows) {
  return write_all(path, rows);
}
Status write_positions_csv(const std::filesystem::path& path, std::span<const PositionRow> rows) {
  return write_all(path, rows);
}
Status write_detections_csv(const std::filesystem::path& path, std::span<const DetectionRow> rows) {
  return write_all(path, rows);
}

}  // namespace vlp
