#include "core/orientation/gabor_bank.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>
#include <utility>

namespace ss {
namespace {

constexpr double kPi = std::numbers::pi;

// scikit-image's gabor_kernel, real part, written out independently of the library code.
double reference_value(int bin, int x, int y) {
  const double t = kPi - bin * kPi / 180.0;
  const double rx = x * std::cos(t) + y * std::sin(t);
  const double ry = -x * std::sin(t) + y * std::cos(t);
  return std::exp(-0.5 * (rx * rx / (1.8 * 1.8) + ry * ry / (2.4 * 2.4))) /
         (2.0 * kPi * 1.8 * 2.4) * std::cos(2.0 * kPi * 0.23 * rx);
}

TEST(GaborBank, HalfSizesFollowTheThreeSigmaRule) {
  std::set<std::pair<int, int>> sizes;
  for (int b = 0; b < kOrientationBins; ++b) {
    const GaborKernel& k = gabor_bank()[b];
    const double t = kPi - b * kPi / 180.0;
    const double ct = std::abs(std::cos(t)), st = std::abs(std::sin(t));
    EXPECT_EQ(k.half_width, static_cast<int>(std::ceil(std::max({5.4 * ct, 7.2 * st, 1.0})))) << b;
    EXPECT_EQ(k.half_height, static_cast<int>(std::ceil(std::max({7.2 * ct, 5.4 * st, 1.0})))) << b;
    EXPECT_EQ(k.values.size(), static_cast<std::size_t>(k.width() * k.height()));
    sizes.insert({k.width(), k.height()});
  }
  // Vertical strands (bin 0) use a kernel elongated along y, horizontal ones (bin 90) along x.
  EXPECT_EQ(gabor_bank()[0].width(), 13);
  EXPECT_EQ(gabor_bank()[0].height(), 17);
  EXPECT_EQ(gabor_bank()[90].width(), 17);
  EXPECT_EQ(gabor_bank()[90].height(), 13);
  const std::set<std::pair<int, int>> expected = {{11, 13}, {11, 15}, {13, 11}, {13, 13}, {13, 15},
                                                  {13, 17}, {15, 11}, {15, 13}, {17, 13}};
  EXPECT_EQ(sizes, expected);
  for (const auto& [w, h] : sizes) {
    EXPECT_LE(std::max(w, h), 2 * kGaborMaxHalfSize + 1);
    EXPECT_FALSE(w == 17 && h == 17);
  }
}

TEST(GaborBank, ValuesMatchTheFormula) {
  for (int b : {0, 1, 17, 45, 89, 90, 91, 133, 179}) {
    const GaborKernel& k = gabor_bank()[b];
    for (int y = -k.half_height; y <= k.half_height; ++y)
      for (int x = -k.half_width; x <= k.half_width; ++x)
        EXPECT_NEAR(k.at(x, y), reference_value(b, x, y), 1e-15) << b << " " << x << " " << y;
    EXPECT_EQ(k.at(k.half_width + 1, 0), 0.0);
    EXPECT_EQ(k.at(0, -k.half_height - 1), 0.0);
    EXPECT_NEAR(k.at(0, 0), 1.0 / (2.0 * kPi * 1.8 * 2.4), 1e-15);
  }
  // A value away from the axes, worked by hand for bin 30 at (2, -1): t = 150 degrees.
  const double rx = 2 * std::cos(5 * kPi / 6) - std::sin(5 * kPi / 6);
  const double ry = -2 * std::sin(5 * kPi / 6) - std::cos(5 * kPi / 6);
  EXPECT_NEAR(gabor_bank()[30].at(2, -1),
              std::exp(-0.5 * (rx * rx / 3.24 + ry * ry / 5.76)) / (2 * kPi * 4.32) *
                  std::cos(2 * kPi * 0.23 * rx),
              1e-15);
}

TEST(GaborBank, SymmetriesTheFastMethodReliesOn) {
  for (int b = 0; b < kOrientationBins; ++b) {
    const GaborKernel& k = gabor_bank()[b];
    const GaborKernel& m = gabor_bank()[(180 - b) % 180];
    const GaborKernel& t = gabor_bank()[(270 - b) % 180];
    EXPECT_EQ(k.half_width, m.half_width) << b;
    EXPECT_EQ(k.half_height, m.half_height) << b;
    EXPECT_EQ(k.half_width, t.half_height) << b;
    EXPECT_EQ(k.half_height, t.half_width) << b;
    for (int y = -kGaborMaxHalfSize; y <= kGaborMaxHalfSize; ++y)
      for (int x = -kGaborMaxHalfSize; x <= kGaborMaxHalfSize; ++x) {
        EXPECT_NEAR(k.at(x, y), k.at(-x, -y), 1e-16) << b;  // point symmetry
        EXPECT_NEAR(k.at(x, y), m.at(-x, y), 1e-16) << b;   // mirror: b and 180 - b
        EXPECT_NEAR(k.at(x, y), t.at(y, x), 1e-16) << b;    // transpose: b and 90 - b
      }
  }
}

TEST(GaborBank, KernelOfABinAndBadBins) {
  EXPECT_EQ(gabor_kernel(42).values, gabor_bank()[42].values);
  EXPECT_THROW(gabor_kernel(-1), std::out_of_range);
  EXPECT_THROW(gabor_kernel(180), std::out_of_range);
}

}  // namespace
}  // namespace ss
