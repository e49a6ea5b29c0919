// Every CSV reader of the recording format on the same text: each either
// returns rows that obey the format's rules or an error.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "recording/recording_csv.h"
#include "recording/recording_paths.h"

namespace {

template <typename Rows>
void check_order(const Rows& rows, bool strictly_increasing) {
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].t_ns < rows[i - 1].t_ns) std::abort();
    if (strictly_increasing && rows[i].t_ns == rows[i - 1].t_ns) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (auto rows = vlp::parse_frames_csv(text, "frames.csv")) {
    check_order(*rows, false);
    for (const auto& row : *rows) {
      if (row.roi_x < 0 || row.roi_y < 0 || vlp::recording_path_problem(row.image)) std::abort();
    }
  }
  if (auto rows = vlp::parse_yaw_csv(text, "yaw.csv")) check_order(*rows, true);
  if (auto rows = vlp::parse_odom_csv(text, "odom.csv")) check_order(*rows, true);
  if (auto rows = vlp::parse_pose_csv(text, "truth.csv")) check_order(*rows, true);
  if (auto rows = vlp::parse_positions_csv(text, "positions.csv")) check_order(*rows, false);
  if (auto rows = vlp::parse_detections_csv(text, "detections.csv")) check_order(*rows, false);
  return 0;
}
