// Writers for each CSV of the recording format (recording_csv.h).
#include "recording/recording_csv.h"
#include "recording/row_checks.h"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vlp {
namespace {

// The kinds of field the format writes, each with its precision.
struct Int { std::int64_t value; };
struct Metres { double value; };  // also m/s
struct Angle { double value; };   // also rad/s
struct Pixels { double value; };
struct Hertz { double value; };
struct Text { std::string_view value; };
struct OptionalInt { const std::optional<std::uint32_t>& value; };  // empty field if unset
struct IdList { const std::vector<std::uint32_t>& value; };         // ';'-separated

void append_field(std::string& out, Int f) { append_int(out, f.value); }
void append_field(std::string& out, Metres f) { append_fixed(out, f.value, kMetreDecimals); }
void append_field(std::string& out, Angle f) { append_general(out, f.value, kAngleDigits); }
void append_field(std::string& out, Pixels f) { append_fixed(out, f.value, kPixelDecimals); }
void append_field(std::string& out, Hertz f) { append_general(out, f.value, kFrequencyDigits); }
void append_field(std::string& out, Text f) { append_text_field(out, f.value); }
void append_field(std::string& out, OptionalInt f) {
  if (f.value) append_int(out, *f.value);
}
void append_field(std::string& out, IdList f) {
  for (std::size_t i = 0; i < f.value.size(); ++i) {
    if (i != 0) out += ';';
    append_int(out, f.value[i]);
  }
}

// One row: the fields in column order, comma-separated.
template <typename... Fields>
void append_row(std::string& out, const Fields&... fields) {
  bool first = true;
  const auto one = [&](const auto& field) {
    if (!first) out += ',';
    first = false;
    append_field(out, field);
  };
  (one(fields), ...);
}

// Header and row text of each file; the column names are the format's.
template <typename Row>
struct RowFormat;

template <>
struct RowFormat<FrameRow> {
  static constexpr std::string_view kHeader = "t_ns,image,roi_x,roi_y";
  static void format(std::string& out, const FrameRow& r) {
    append_row(out, Int{r.t_ns}, Text{r.image}, Int{r.roi_x}, Int{r.roi_y});
  }
};

template <>
struct RowFormat<YawRow> {
  static constexpr std::string_view kHeader = "t_ns,yaw_rad,source";
  static void format(std::string& out, const YawRow& r) {
    append_row(out, Int{r.t_ns}, Angle{r.yaw_rad}, Text{to_string(r.source)});
  }
};

template <>
struct RowFormat<OdomRow> {
  static constexpr std::string_view kHeader = "t_ns,x,y,yaw,vx,wz";
  static void format(std::string& out, const OdomRow& r) {
    append_row(out, Int{r.t_ns}, Metres{r.x_m}, Metres{r.y_m}, Angle{r.yaw_rad}, Metres{r.vx_mps}, Angle{r.wz_radps});
  }
};

template <>
struct RowFormat<PoseRow> {
  static constexpr std::string_view kHeader = "t_ns,x,y,z,yaw";
  static void format(std::string& out, const PoseRow& r) {
    append_row(out, Int{r.t_ns}, Metres{r.x_m}, Metres{r.y_m}, Metres{r.z_m}, Angle{r.yaw_rad});
  }
};

template <>
struct RowFormat<PositionRow> {
  static constexpr std::string_view kHeader = "t_ns,x,y,z,yaw,source,led_ids";
  static void format(std::string& out, const PositionRow& r) {
    append_row(out, Int{r.t_ns}, Metres{r.x_m}, Metres{r.y_m}, Metres{r.z_m}, Angle{r.yaw_rad},
               Text{to_string(r.source)}, IdList{r.led_ids});
  }
};

template <>
struct RowFormat<DetectionRow> {
  static constexpr std::string_view kHeader = "t_ns,image,led_id,frequency_hz,u,v,diameter_px";
  static void format(std::string& out, const DetectionRow& r) {
    append_row(out, Int{r.t_ns}, Text{r.image}, OptionalInt{r.led_id}, Hertz{r.frequency_hz}, Pixels{r.u_px},
               Pixels{r.v_px}, Pixels{r.diameter_px});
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

namespace {

template <typename Row>
Status check_output(const Row& row) {
  if (std::optional<RowProblem> p = check_row(row))
    return make_error(ErrorCode::kInvalidArgument, "field " + std::string(p->field) + ": " + p->what);
  return Status::Ok();
}

}  // namespace

Status check_output_row(const PositionRow& row) { return check_output(row); }
Status check_output_row(const DetectionRow& row) { return check_output(row); }

}  // namespace vlp
