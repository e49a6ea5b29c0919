#pragma once
// Separable Gaussian blur of a small float image (a light's bounding box),
// standing in for the lens's point-spread function. Beyond its border the
// image is taken to continue as its edge pixels: inside the sensor a
// renderer's box ends in a margin of dark pixels anyway, and where a box is
// cut by the sensor edge the light does continue past it.

#include <vector>

namespace vlp::sim {

// Blurs `image` (width_px * height_px floats, row-major) in place.
// sigma_px <= 0 leaves it unchanged. `scratch` is resized as needed and may
// be reused between calls to avoid allocation.
void gaussian_blur(std::vector<float>& image, int width_px, int height_px, double sigma_px,
                   std::vector<float>& scratch);

// Kernel half-width used for sigma_px: ceil(3 sigma).
int gaussian_radius_px(double sigma_px);

}  // namespace vlp::sim
