#pragma once
// An 8-bit RGB photo of straight stripes at `theta_deg` (0.23 cycles per pixel), the input of the
// orient command tests: its orientation map is known.
#include "core/io/png_image.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

namespace ss::test {

inline Image8 stripe_photo(int w, int h, double theta_deg) {
  const double t = theta_deg * std::numbers::pi / 180.0;
  Image8 im{w, h, 3, std::vector<std::uint8_t>(3 * static_cast<std::size_t>(w) * h)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double v =
          128 + 90 * std::cos(2 * std::numbers::pi * 0.23 * (x * std::cos(t) - y * std::sin(t)));
      for (int c = 0; c < 3; ++c) im.pixels[3 * (y * w + x) + c] = static_cast<std::uint8_t>(v);
    }
  return im;
}

}  // namespace ss::test
