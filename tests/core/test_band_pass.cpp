#include "core/orientation/band_pass.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace ss {
namespace {

FloatImage random_image(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 255.0f);
  FloatImage im{w, h, std::vector<float>(static_cast<std::size_t>(w) * h)};
  for (float& v : im.pixels) v = u(rng);
  return im;
}

// The 2D sum written out: every tap of both axes at once, clamped indices, double.
double direct_blur(const FloatImage& im, int x, int y, double sigma) {
  const int r = static_cast<int>(4.0 * sigma + 0.5);
  double norm = 0.0;
  for (int i = -r; i <= r; ++i) norm += std::exp(-0.5 * i * i / (sigma * sigma));
  double sum = 0.0;
  for (int j = -r; j <= r; ++j)
    for (int i = -r; i <= r; ++i) {
      const int xx = std::clamp(x + i, 0, im.width - 1), yy = std::clamp(y + j, 0, im.height - 1);
      sum += std::exp(-0.5 * (i * i + j * j) / (sigma * sigma)) * im.at(xx, yy);
    }
  return sum / (norm * norm);
}

TEST(BandPass, GaussianWeightsUseScipysRadius) {
  const auto w04 = gaussian_weights(0.4);
  const auto w10 = gaussian_weights(10.0);
  EXPECT_EQ(w04.size(), 5u);   // int(1.6 + 0.5) = 2
  EXPECT_EQ(w10.size(), 81u);  // int(40.5) = 40
  EXPECT_EQ(gaussian_weights(1.0).size(), 9u);
  EXPECT_EQ(gaussian_weights(0.1).size(), 1u);
  for (const auto* w : {&w04, &w10}) {
    double sum = 0.0;
    for (double v : *w) sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-15);
    const std::size_t r = w->size() / 2;
    for (std::size_t i = 0; i < r; ++i) EXPECT_EQ((*w)[i], (*w)[w->size() - 1 - i]);
  }
  EXPECT_NEAR(w04[3] / w04[2], std::exp(-0.5 / 0.16), 1e-15);
  EXPECT_NEAR(w10[40 + 7] / w10[40], std::exp(-0.5 * 49 / 100.0), 1e-15);
  EXPECT_THROW(gaussian_weights(0.0), std::invalid_argument);
  EXPECT_THROW(gaussian_weights(-1.0), std::invalid_argument);
}

TEST(BandPass, GreyWeights) {
  RgbImage rgb{3, 1, {255, 0, 0, 0, 255, 0, 10, 20, 30}};
  const FloatImage g = grey_image(rgb);
  EXPECT_FLOAT_EQ(g.pixels[0], 0.2989f * 255.0f);
  EXPECT_FLOAT_EQ(g.pixels[1], 0.5870f * 255.0f);
  EXPECT_FLOAT_EQ(g.pixels[2], static_cast<float>(0.2989 * 10 + 0.5870 * 20 + 0.1140 * 30));
  EXPECT_THROW(grey_image(RgbImage{2, 2, std::vector<float>(11)}), std::invalid_argument);
  EXPECT_THROW(grey_image(RgbImage{}), std::invalid_argument);
}

TEST(BandPass, MatchesTheDirectDifferenceOfGaussians) {
  // 37x23 is smaller than the wide Gaussian's radius of 40: the "nearest" border dominates.
  for (const auto& [w, h] : {std::pair{37, 23}, std::pair{90, 70}, std::pair{1, 5}}) {
    const FloatImage im = random_image(w, h, static_cast<unsigned>(w * 100 + h));
    const FloatImage band = band_pass(im);
    ASSERT_EQ(band.width, w);
    ASSERT_EQ(band.height, h);
    double worst = 0.0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double expected = direct_blur(im, x, y, 0.4) - direct_blur(im, x, y, 10.0);
        worst = std::max(worst, std::abs(band.at(x, y) - expected) / (1.0 + std::abs(expected)));
      }
    EXPECT_LT(worst, 1e-6) << w << "x" << h;  // float rounding of the result, nothing more
  }
}

TEST(BandPass, BlurIsTheSeparableFilter) {
  const FloatImage im = random_image(30, 20, 5);
  const std::vector<double> blur = gaussian_blur(im, 1.5);
  for (int y = 0; y < im.height; y += 3)
    for (int x = 0; x < im.width; x += 4)
      EXPECT_NEAR(blur[static_cast<std::size_t>(y) * im.width + x], direct_blur(im, x, y, 1.5),
                  1e-10);
}

TEST(BandPass, ConstantsAndRampsVanish) {
  FloatImage flat{50, 40, std::vector<float>(2000, 77.0f)};
  for (float v : band_pass(flat).pixels) EXPECT_NEAR(v, 0.0f, 1e-9f);
  // Away from the border a linear ramp is unchanged by any symmetric blur.
  FloatImage ramp{120, 100, std::vector<float>(12000)};
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 120; ++x) ramp.pixels[y * 120 + x] = 0.5f * x + 0.25f * y;
  const FloatImage b = band_pass(ramp);
  EXPECT_NEAR(b.at(60, 50), 0.0f, 1e-4f);
}

TEST(BandPass, ThreadCountDoesNotChangeTheResult) {
  const FloatImage im = random_image(80, 66, 9);
  EXPECT_EQ(band_pass(im, 1).pixels, band_pass(im, 0).pixels);
  EXPECT_EQ(band_pass(im, 2).pixels, band_pass(im, 0).pixels);
}

TEST(BandPass, RejectsBadImages) {
  EXPECT_THROW(band_pass(FloatImage{}), std::invalid_argument);
  EXPECT_THROW(band_pass(FloatImage{4, 4, std::vector<float>(15)}), std::invalid_argument);
  FloatImage nan{4, 4, std::vector<float>(16, 1.0f)};
  nan.pixels[5] = std::numeric_limits<float>::quiet_NaN();
  try {
    band_pass(nan);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("(1, 1)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ss
