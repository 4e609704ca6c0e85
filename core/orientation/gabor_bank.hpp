#pragma once
// The bank of 180 real Gabor kernels of the Neural Haircut orientation maps.
//
// Kernel b (b = 0..179) is the real part of scikit-image's
// gabor_kernel(frequency = 0.23, theta = pi - theta_b, sigma_x = 1.8, sigma_y = 2.4) with
// theta_b = b * pi / 180:
//   g(x, y) = exp(-(rx^2 / sx^2 + ry^2 / sy^2) / 2) / (2 pi sx sy) * cos(2 pi f rx),
//   rx = x cos t + y sin t, ry = -x sin t + y cos t, t = pi - theta_b,
// sampled on integer offsets with half-sizes ceil(max(|3 sx cos t|, |3 sy sin t|, 1)) along x and
// ceil(max(|3 sy cos t|, |3 sx sin t|, 1)) along y (widths 11..17, heights 11..17; the largest
// kernels are 13x17 and 17x13, none is 17x17). x runs along image columns (right), y along rows
// (down). Every kernel is point-symmetric, g(-x, -y) = g(x, y), so correlating an image with it
// equals convolving; mirroring and transposing map the bank onto itself:
// g_{180-b}(x, y) = g_b(-x, y) and g_{90-b}(x, y) = g_b(y, x) (bins modulo 180).
#include <array>
#include <vector>

namespace ss {

inline constexpr int kOrientationBins = 180;
inline constexpr double kGaborFrequency = 0.23;  // cycles per pixel
inline constexpr double kGaborSigmaX = 1.8;      // pixels, across the strand
inline constexpr double kGaborSigmaY = 2.4;      // pixels, along the strand
// Largest half-size of any kernel of the bank along x or y.
inline constexpr int kGaborMaxHalfSize = 8;

struct GaborKernel {
  int half_width = 0, half_height = 0;  // the kernel spans [-half_width, half_width] in x, etc.
  std::vector<double> values;           // (2 half_height + 1) rows of (2 half_width + 1), y-major

  int width() const { return 2 * half_width + 1; }
  int height() const { return 2 * half_height + 1; }
  // The value at offset (x, y) from the centre; 0 outside the kernel's support.
  double at(int x, int y) const {
    if (x < -half_width || x > half_width || y < -half_height || y > half_height) return 0.0;
    return values[static_cast<std::size_t>(y + half_height) * width() + (x + half_width)];
  }
};

// Kernel for bin `bin` (0..179) by the formula above; std::out_of_range for other bins.
GaborKernel gabor_kernel(int bin);
// All 180 kernels, computed once.
const std::array<GaborKernel, kOrientationBins>& gabor_bank();

}  // namespace ss
