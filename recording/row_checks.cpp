#include "recording/row_checks.h"

#include <cmath>

#include "core/camera_model.h"
#include "recording/csv_writer.h"
#include "recording/recording_csv.h"
#include "recording/recording_paths.h"

namespace vlp {
namespace {

std::string number_text(double value) {
  std::string out;
  append_general(out, value, 17);
  return out;
}

std::optional<RowProblem> check_time(TimeNs t_ns) {
  // Robot clocks count from boot; a negative time is a writer's bug, and
  // keeping times >= 0 keeps differences of them from overflowing.
  if (t_ns < 0) return RowProblem{"t_ns", std::to_string(t_ns) + " is negative"};
  return std::nullopt;
}

std::optional<RowProblem> check_real(std::string_view field, double value, double max_abs) {
  if (!std::isfinite(value)) return RowProblem{field, number_text(value) + " is not a finite number"};
  if (std::abs(value) > max_abs) {
    return RowProblem{field, number_text(value) + " is beyond +-" + number_text(max_abs)};
  }
  return std::nullopt;
}

std::optional<RowProblem> check_non_negative(std::string_view field, double value, double max) {
  if (auto p = check_real(field, value, max)) return p;
  if (value < 0.0) return RowProblem{field, number_text(value) + " is negative"};
  return std::nullopt;
}

std::optional<RowProblem> check_image(std::string_view path) {
  if (auto problem = recording_path_problem(path)) {
    return RowProblem{"image", "'" + std::string(path.substr(0, 64)) + "': " + *problem};
  }
  return std::nullopt;
}

// Unwrapped yaw may exceed pi, but not by so much that float resolution is gone.
constexpr double kMaxAbsAngleRad = 1e6;
constexpr double kMaxAbsSpeedMps = 1e3;
constexpr double kMaxAbsYawRateRadps = 1e3;

}  // namespace

std::optional<RowProblem> check_row(const FrameRow& row) {
  if (auto p = check_time(row.t_ns)) return p;
  if (auto p = check_image(row.image)) return p;
  if (row.roi_x < 0 || row.roi_x >= kMaxSensorWidthPx) {
    return RowProblem{"roi_x", std::to_string(row.roi_x) + " is outside 0.." + std::to_string(kMaxSensorWidthPx - 1)};
  }
  if (row.roi_y < 0 || row.roi_y >= kMaxSensorHeightPx) {
    return RowProblem{"roi_y", std::to_string(row.roi_y) + " is outside 0.." + std::to_string(kMaxSensorHeightPx - 1)};
  }
  return std::nullopt;
}

std::optional<RowProblem> check_row(const YawRow& row) {
  if (auto p = check_time(row.t_ns)) return p;
  return check_real("yaw_rad", row.yaw_rad, kMaxAbsAngleRad);
}

std::optional<RowProblem> check_row(const OdomRow& row) {
  if (auto p = check_time(row.t_ns)) return p;
  if (auto p = check_real("x", row.x_m, kMaxAbsCoordinateM)) return p;
  if (auto p = check_real("y", row.y_m, kMaxAbsCoordinateM)) return p;
  if (auto p = check_real("yaw", row.yaw_rad, kMaxAbsAngleRad)) return p;
  if (auto p = check_real("vx", row.vx_mps, kMaxAbsSpeedMps)) return p;
  return check_real("wz", row.wz_radps, kMaxAbsYawRateRadps);
}

std::optional<RowProblem> check_row(const PoseRow& row) {
  if (auto p = check_time(row.t_ns)) return p;
  if (auto p = check_real("x", row.x_m, kMaxAbsCoordinateM)) return p;
  if (auto p = check_real("y", row.y_m, kMaxAbsCoordinateM)) return p;
  if (auto p = check_real("z", row.z_m, kMaxAbsCoordinateM)) return p;
  return check_real("yaw", row.yaw_rad, kMaxAbsAngleRad);
}

std::optional<RowProblem> check_row(const PositionRow& row) {
  if (auto p = check_time(row.t_ns)) return p;
  if (auto p = check_real("x", row.x_m, kMaxAbsCoordinateM)) return p;
  if (auto p = check_real("y", row.y_m, kMaxAbsCoordinateM)) return p;
  if (auto p = check_real("z", row.z_m, kMaxAbsCoordinateM)) return p;
  if (auto p = check_real("yaw", row.yaw_rad, kMaxAbsAngleRad)) return p;
  if (row.led_ids.size() > kMaxLedIdsPerPosition) {
    return RowProblem{"led_ids", std::to_string(row.led_ids.size()) + " ids, over the limit " +
                                     std::to_string(kMaxLedIdsPerPosition)};
  }
  return std::nullopt;
}

std::optional<RowProblem> check_row(const DetectionRow& row) {
  if (auto p = check_time(row.t_ns)) return p;
  // Detections from a live stream may name no image.
  if (!row.image.empty()) {
    if (auto p = check_image(row.image)) return p;
  }
  if (auto p = check_non_negative("frequency_hz", row.frequency_hz, kMaxLedFrequencyHz * 10.0)) return p;
  if (auto p = check_real("u", row.u_px, kMaxAbsPixel)) return p;
  if (auto p = check_real("v", row.v_px, kMaxAbsPixel)) return p;
  return check_non_negative("diameter_px", row.diameter_px, kMaxAbsPixel);
}

std::optional<std::string> time_order_problem(TimeNs previous_t_ns, TimeNs current_t_ns, bool strictly_increasing) {
  if (current_t_ns < previous_t_ns) {
    return std::to_string(current_t_ns) + " is before the previous row's " + std::to_string(previous_t_ns) +
           " (rows must be in time order)";
  }
  if (strictly_increasing && current_t_ns == previous_t_ns) {
    return std::to_string(current_t_ns) + " repeats the previous row's time (must increase)";
  }
  return std::nullopt;
}

}  // namespace vlp
