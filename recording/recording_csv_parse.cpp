// Parsers for each CSV of the recording format (recording_csv.h).
#include <algorithm>
#include <initializer_list>
#include <limits>

#include "recording/csv.h"
#include "recording/recording_csv.h"
#include "recording/row_checks.h"
#include "recording/text_file.h"

namespace vlp {
namespace {

// Reads typed fields of one row, keeping the first error, so that a row's
// parser reads as a list of its columns.
class RowFields {
 public:
  explicit RowFields(const CsvReader& reader) : reader_(reader) {}

  void time(std::size_t k, TimeNs& out) {
    if (!status_) return;
    auto v = reader_.int64_field(k);
    if (!v) status_ = v.error();
    else out = *v;
  }
  void real(std::size_t k, double& out) {
    if (!status_) return;
    auto v = reader_.finite_double_field(k);
    if (!v) status_ = v.error();
    else out = *v;
  }
  void pixel_offset(std::size_t k, int& out) {
    if (!status_) return;
    auto v = reader_.int64_field(k);
    if (!v) {
      status_ = v.error();
    } else if (*v < 0 || *v > std::numeric_limits<int>::max()) {
      status_ = reader_.field_error(k, ErrorCode::kInvalidArgument, std::to_string(*v) + " is not a pixel offset >= 0");
    } else {
      out = static_cast<int>(*v);
    }
  }
  void led_id(std::size_t k, std::uint32_t& out) { led_id_text(k, reader_.field(k), out); }
  void optional_led_id(std::size_t k, std::optional<std::uint32_t>& out) {
    if (reader_.field(k).empty()) return;
    std::uint32_t id = 0;
    led_id_text(k, reader_.field(k), id);
    out = id;
  }
  // "3;7;12", empty for none; a trailing ';' or an empty id is an error.
  void led_id_list(std::size_t k, std::vector<std::uint32_t>& out) {
    const std::string_view text = reader_.field(k);
    if (text.empty()) return;
    std::size_t begin = 0;
    while (status_) {
      const std::size_t end = std::min(text.find(';', begin), text.size());
      if (out.size() >= kMaxLedIdsPerPosition) {
        status_ = reader_.field_error(k, ErrorCode::kLimitExceeded,
                                      "more than " + std::to_string(kMaxLedIdsPerPosition) + " LED ids");
        return;
      }
      std::string_view part = text.substr(begin, end - begin);
      while (!part.empty() && part.front() == ' ') part.remove_prefix(1);
      while (!part.empty() && part.back() == ' ') part.remove_suffix(1);
      std::uint32_t id = 0;
      led_id_text(k, part, id);
      if (!status_) return;
      out.push_back(id);
      if (end == text.size()) return;
      begin = end + 1;
    }
  }
  template <typename Enum>
  void enumeration(std::size_t k, Enum& out, std::optional<Enum> (*from_string)(std::string_view),
                   std::string_view allowed) {
    if (!status_) return;
    if (auto v = from_string(reader_.field(k))) {
      out = *v;
    } else {
      status_ = reader_.field_error(k, ErrorCode::kParseError,
                                    "'" + std::string(reader_.field(k).substr(0, 48)) + "' is not one of " +
                                        std::string(allowed));
    }
  }
  void text(std::size_t k, std::string& out) {
    if (status_) out = reader_.field(k);
  }

  const Status& status() const { return status_; }

 private:
  void led_id_text(std::size_t k, std::string_view text, std::uint32_t& out) {
    if (!status_) return;
    auto v = parse_int64(text);
    if (!v || *v < 0 || *v > std::numeric_limits<std::uint32_t>::max()) {
      status_ = reader_.field_error(k, ErrorCode::kParseError,
                                    "'" + std::string(text.substr(0, 48)) + "' is not an LED id (0..4294967295)");
      return;
    }
    out = static_cast<std::uint32_t>(*v);
  }

  const CsvReader& reader_;
  Status status_;
};

// Header, rows, value checks and time order, common to every file.
template <typename Row, typename ParseRow>
Expected<std::vector<Row>> parse_rows(std::string_view text, std::string_view source_name,
                                      std::initializer_list<std::string_view> columns, ParseRow parse_row) {
  auto reader = CsvReader::open(text, std::string(source_name), columns);
  if (!reader) return reader.error();
  std::vector<Row> rows;
  while (true) {
    auto more = reader->next();
    if (!more) return more.error();
    if (!*more) break;
    Row row;
    RowFields fields(*reader);
    parse_row(fields, row);
    if (!fields.status()) return fields.status().error();
    if (auto problem = check_row(row)) {
      return reader->column_error(problem->field, ErrorCode::kInvalidArgument, problem->what);
    }
    if (!rows.empty()) {
      if (auto problem = time_order_problem(rows.back().t_ns, row.t_ns, kStrictlyIncreasingTime<Row>)) {
        return reader->column_error("t_ns", ErrorCode::kOutOfOrder, *problem);
      }
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

template <typename Row>
Expected<std::vector<Row>> read_rows(const std::filesystem::path& path,
                                     Expected<std::vector<Row>> (*parse)(std::string_view, std::string_view)) {
  auto text = read_text_file(path, kMaxCsvFileBytes);
  if (!text) return text.error();
  return parse(*text, path.string());
}

}  // namespace

Expected<std::vector<FrameRow>> parse_frames_csv(std::string_view text, std::string_view source_name) {
  return parse_rows<FrameRow>(text, source_name, {"t_ns", "image", "roi_x", "roi_y"},
                              [](RowFields& f, FrameRow& row) {
                                f.time(0, row.t_ns);
                                f.text(1, row.image);
                                f.pixel_offset(2, row.roi_x);
                                f.pixel_offset(3, row.roi_y);
                              });
}

Expected<std::vector<YawRow>> parse_yaw_csv(std::string_view text, std::string_view source_name) {
  return parse_rows<YawRow>(text, source_name, {"t_ns", "yaw_rad", "source"}, [](RowFields& f, YawRow& row) {
    f.time(0, row.t_ns);
    f.real(1, row.yaw_rad);
    f.enumeration(2, row.source, &yaw_source_from_string, "imu, imu_mag, odom, fused");
  });
}

Expected<std::vector<OdomRow>> parse_odom_csv(std::string_view text, std::string_view source_name) {
  return parse_rows<OdomRow>(text, source_name, {"t_ns", "x", "y", "yaw", "vx", "wz"},
                             [](RowFields& f, OdomRow& row) {
                               f.time(0, row.t_ns);
                               f.real(1, row.x_m);
                               f.real(2, row.y_m);
                               f.real(3, row.yaw_rad);
                               f.real(4, row.vx_mps);
                               f.real(5, row.wz_radps);
                             });
}

Expected<std::vector<PoseRow>> parse_pose_csv(std::string_view text, std::string_view source_name) {
  return parse_rows<PoseRow>(text, source_name, {"t_ns", "x", "y", "z", "yaw"}, [](RowFields& f, PoseRow& row) {
    f.time(0, row.t_ns);
    f.real(1, row.x_m);
    f.real(2, row.y_m);
    f.real(3, row.z_m);
    f.real(4, row.yaw_rad);
  });
}

Expected<std::vector<PositionRow>> parse_positions_csv(std::string_view text, std::string_view source_name) {
  return parse_rows<PositionRow>(text, source_name, {"t_ns", "x", "y", "z", "yaw", "source", "led_ids"},
                                 [](RowFields& f, PositionRow& row) {
                                   f.time(0, row.t_ns);
                                   f.real(1, row.x_m);
                                   f.real(2, row.y_m);
                                   f.real(3, row.z_m);
                                   f.real(4, row.yaw_rad);
                                   f.enumeration(5, row.source, &position_source_from_string, "vlp, odom, fused");
                                   f.led_id_list(6, row.led_ids);
                                 });
}

Expected<std::vector<DetectionRow>> parse_detections_csv(std::string_view text, std::string_view source_name) {
  return parse_rows<DetectionRow>(text, source_name,
                                  {"t_ns", "image", "led_id", "frequency_hz", "u", "v", "diameter_px"},
                                  [](RowFields& f, DetectionRow& row) {
                                    f.time(0, row.t_ns);
                                    f.text(1, row.image);
                                    f.optional_led_id(2, row.led_id);
                                    f.real(3, row.frequency_hz);
                                    f.real(4, row.u_px);
                                    f.real(5, row.v_px);
                                    f.real(6, row.diameter_px);
                                  });
}

Expected<std::vector<FrameRow>> read_frames_csv(const std::filesystem::path& path) {
  return read_rows<FrameRow>(path, &parse_frames_csv);
}
Expected<std::vector<YawRow>> read_yaw_csv(const std::filesystem::path& path) {
  return read_rows<YawRow>(path, &parse_yaw_csv);
}
Expected<std::vector<OdomRow>> read_odom_csv(const std::filesystem::path& path) {
  return read_rows<OdomRow>(path, &parse_odom_csv);
}
Expected<std::vector<PoseRow>> read_pose_csv(const std::filesystem::path& path) {
  return read_rows<PoseRow>(path, &parse_pose_csv);
}
Expected<std::vector<PositionRow>> read_positions_csv(const std::filesystem::path& path) {
  return read_rows<PositionRow>(path, &parse_positions_csv);
}
Expected<std::vector<DetectionRow>> read_detections_csv(const std::filesystem::path& path) {
  return read_rows<DetectionRow>(path, &parse_detections_csv);
}

}  // namespace vlp
