#pragma once
// An LED region of interest: a rectangle of the full sensor frame.

namespace vlp {

struct Roi {
  int x_px = 0;  // top-left column in the full sensor frame
  int y_px = 0;  // top-left row in the full sensor frame
  int width_px = 0;
  int height_px = 0;
};

}  // namespace vlp
