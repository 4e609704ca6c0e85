#include "core/orientation/gabor_bank.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace ss {

GaborKernel gabor_kernel(int bin) {
  if (bin < 0 || bin >= kOrientationBins)
    throw std::out_of_range("gabor_kernel: bin " + std::to_string(bin) + " is not in 0..179");
  constexpr double pi = std::numbers::pi;
  const double sx = kGaborSigmaX, sy = kGaborSigmaY;
  const double theta = bin * pi / kOrientationBins;
  const double t = pi - theta;
  const double ct = std::cos(t), st = std::sin(t);
  GaborKernel k;
  // Same expressions (n_stds = 3) as scikit-image, so the sizes agree at the boundaries too.
  k.half_width = static_cast<int>(
      std::ceil(std::max({std::abs(3.0 * sx * ct), std::abs(3.0 * sy * st), 1.0})));
  k.half_height = static_cast<int>(
      std::ceil(std::max({std::abs(3.0 * sy * ct), std::abs(3.0 * sx * st), 1.0})));
  k.values.resize(static_cast<std::size_t>(k.width()) * k.height());
  const double norm = 1.0 / (2.0 * pi * sx * sy);
  std::size_t i = 0;
  for (int y = -k.half_height; y <= k.half_height; ++y)
    for (int x = -k.half_width; x <= k.half_width; ++x) {
      const double rx = x * ct + y * st;
      const double ry = -x * st + y * ct;
      k.values[i++] = std::exp(-0.5 * (rx * rx / (sx * sx) + ry * ry / (sy * sy))) * norm *
                      std::cos(2.0 * pi * kGaborFrequency * rx);
    }
  return k;
}

const std::array<GaborKernel, kOrientationBins>& gabor_bank() {
  static const std::array<GaborKernel, kOrientationBins> bank = [] {
    std::array<GaborKernel, kOrientationBins> b;
    for (int i = 0; i < kOrientationBins; ++i) b[i] = gabor_kernel(i);
    return b;
  }();
  return bank;
}

}  // namespace ss
