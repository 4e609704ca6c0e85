// Tests of PSNR and SSIM: identical images, a constant offset (analytic PSNR), constant images
// (closed-form SSIM), a direct evaluation of Wang et al.'s formula with the Gaussian window,
// masks, luminance and grey images, and bad input.
#include "core/metrics/image_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace ss {
namespace {

Image8 image(int w, int h, int c, std::uint8_t v = 0) {
  Image8 im;
  im.width = w;
  im.height = h;
  im.channels = c;
  im.pixels.assign(im.expected_size(), v);
  return im;
}

Image8 noise(int w, int h, int c, unsigned seed) {
  Image8 im = image(w, h, c);
  std::mt19937 rng(seed);
  for (auto& p : im.pixels) p = static_cast<std::uint8_t>(rng() % 256);
  return im;
}

TEST(ImageMetrics, IdenticalImages) {
  const Image8 a = noise(40, 30, 3, 1);
  const ImageQuality q = compare_image_quality(a, a);
  EXPECT_TRUE(std::isinf(q.psnr_db) && q.psnr_db > 0);
  EXPECT_EQ(q.mse, 0.0);
  EXPECT_NEAR(q.ssim, 1.0, 1e-12);
  EXPECT_EQ(q.pixels, 1200u);
  EXPECT_EQ(q.channels, 3);
  EXPECT_EQ(q.windows, 30u * 20u);
}

TEST(ImageMetrics, ConstantOffsetGivesTheAnalyticPsnr) {
  Image8 a = noise(32, 32, 3, 2);
  for (auto& p : a.pixels) p = static_cast<std::uint8_t>(std::min<int>(p, 200));
  Image8 b = a;
  for (auto& p : b.pixels) p = static_cast<std::uint8_t>(p + 10);
  const ImageQuality q = compare_image_quality(a, b);
  EXPECT_DOUBLE_EQ(q.mse, 100.0);
  EXPECT_NEAR(q.psnr_db, 20.0 * std::log10(255.0 / 10.0), 1e-12);
  EXPECT_NEAR(psnr(a, b), q.psnr_db, 0.0);
  // An offset leaves the structure (variances, covariance) alone: SSIM is the luminance term,
  // just below 1.
  EXPECT_LT(q.ssim, 1.0);
  EXPECT_GT(q.ssim, 0.97);
}

TEST(ImageMetrics, ConstantImagesHaveTheClosedFormSsim) {
  // mu_a = 100, mu_b = 150, no variance: SSIM = (2 ab + C1) / (a^2 + b^2 + C1).
  const Image8 a = image(11, 11, 1, 100), b = image(11, 11, 1, 150);
  const double C1 = (0.01 * 255) * (0.01 * 255);
  const double expected = (2.0 * 100 * 150 + C1) / (100.0 * 100 + 150.0 * 150 + C1);
  const ImageQuality q = compare_image_quality(a, b);
  EXPECT_EQ(q.windows, 1u);
  EXPECT_EQ(q.channels, 1);
  EXPECT_NEAR(q.ssim, expected, 1e-12);
  EXPECT_NEAR(q.psnr_db, 10 * std::log10(255.0 * 255.0 / 2500.0), 1e-12);
}

// Wang et al.'s SSIM of one 11 x 11 window written out directly: Gaussian weights w (sigma 1.5,
// normalised), weighted means, variances and covariance.
double one_window_ssim(const Image8& a, const Image8& b) {
  double w[11][11], sum = 0;
  for (int y = 0; y < 11; ++y)
    for (int x = 0; x < 11; ++x)
      sum += w[y][x] = std::exp(-((x - 5) * (x - 5) + (y - 5) * (y - 5)) / 4.5);
  double ma = 0, mb = 0;
  for (int y = 0; y < 11; ++y)
    for (int x = 0; x < 11; ++x) {
      w[y][x] /= sum;
      ma += w[y][x] * a.pixels[y * 11 + x];
      mb += w[y][x] * b.pixels[y * 11 + x];
    }
  double va = 0, vb = 0, cov = 0;
  for (int y = 0; y < 11; ++y)
    for (int x = 0; x < 11; ++x) {
      const double da = a.pixels[y * 11 + x] - ma, db = b.pixels[y * 11 + x] - mb;
      va += w[y][x] * da * da;
      vb += w[y][x] * db * db;
      cov += w[y][x] * da * db;
    }
  const double C1 = 6.5025, C2 = 58.5225;
  return (2 * ma * mb + C1) * (2 * cov + C2) / ((ma * ma + mb * mb + C1) * (va + vb + C2));
}

TEST(ImageMetrics, MatchesTheFormulaOnOneWindow) {
  // A checkerboard against its inverse: equal means at the centre, strongly negative covariance.
  Image8 a = image(11, 11, 1), b = image(11, 11, 1);
  for (int y = 0; y < 11; ++y)
    for (int x = 0; x < 11; ++x) {
      a.pixels[y * 11 + x] = (x + y) % 2 ? 255 : 0;
      b.pixels[y * 11 + x] = 255 - a.pixels[y * 11 + x];
    }
  const double s = ssim(a, b);
  EXPECT_NEAR(s, one_window_ssim(a, b), 1e-9);
  EXPECT_LT(s, -0.9);
  const Image8 c = noise(11, 11, 1, 3), d = noise(11, 11, 1, 4);
  EXPECT_NEAR(ssim(c, d), one_window_ssim(c, d), 1e-9);
}

TEST(ImageMetrics, MapIsTheMeanOfWindows) {
  const Image8 a = noise(23, 17, 1, 5), b = noise(23, 17, 1, 6);
  std::vector<double> pa(a.pixels.begin(), a.pixels.end()), pb(b.pixels.begin(), b.pixels.end());
  const std::vector<double> map = ssim_map(pa, pb, 23, 17);
  ASSERT_EQ(map.size(), 13u * 7u);
  // The window at map (3, 2) is the 11 x 11 block starting at pixel (3, 2).
  Image8 wa = image(11, 11, 1), wb = image(11, 11, 1);
  for (int y = 0; y < 11; ++y)
    for (int x = 0; x < 11; ++x) {
      wa.pixels[y * 11 + x] = a.pixels[(y + 2) * 23 + x + 3];
      wb.pixels[y * 11 + x] = b.pixels[(y + 2) * 23 + x + 3];
    }
  EXPECT_NEAR(map[2 * 13 + 3], one_window_ssim(wa, wb), 1e-9);
  double mean = 0;
  for (double v : map) mean += v;
  EXPECT_NEAR(ssim(a, b), mean / static_cast<double>(map.size()), 1e-12);
}

TEST(ImageMetrics, MasksLuminanceAndGrey) {
  const Image8 a = noise(30, 30, 3, 7);
  Image8 b = a;
  for (int y = 0; y < 30; ++y)  // damage the right half only
    for (int x = 15; x < 30; ++x)
      for (int c = 0; c < 3; ++c) b.pixels[(y * 30 + x) * 3 + c] = 0;
  Image8 mask = image(30, 30, 1, 0);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 10; ++x) mask.pixels[y * 30 + x] = 255;
  const ImageQuality q = compare_image_quality(a, b, &mask);
  EXPECT_EQ(q.pixels, 300u);
  EXPECT_TRUE(std::isinf(q.psnr_db));
  // Window centres in x 5..9 see only undamaged pixels (x <= 14).
  EXPECT_NEAR(q.ssim, 1.0, 1e-12);
  EXPECT_LT(ssim(a, b), 0.9);

  // Luminance: a grey offset of 10 is an offset of 10 (0.2989 + 0.5870 + 0.1140) in Y.
  const Image8 c = image(12, 12, 3, 100), d = image(12, 12, 3, 110);
  const ImageQuality lq = compare_image_quality(c, d, nullptr, ImageChannels::Luminance);
  EXPECT_EQ(lq.channels, 1);
  EXPECT_NEAR(lq.psnr_db, 20 * std::log10(255.0 / (10 * 0.9999)), 1e-9);
  EXPECT_NEAR(compare_image_quality(c, d).psnr_db, 20 * std::log10(25.5), 1e-9);

  // Grey against grey+alpha compares one channel; grey against RGB replicates the grey.
  const Image8 g = noise(12, 12, 1, 8);
  Image8 ga = image(12, 12, 2), rgb = image(12, 12, 3);
  for (std::size_t p = 0; p < 144; ++p) {
    ga.pixels[p * 2] = g.pixels[p];
    ga.pixels[p * 2 + 1] = 7;
    for (int ch = 0; ch < 3; ++ch) rgb.pixels[p * 3 + ch] = g.pixels[p];
  }
  EXPECT_EQ(compare_image_quality(g, ga).channels, 1);
  EXPECT_TRUE(std::isinf(psnr(g, ga)));
  EXPECT_EQ(compare_image_quality(g, rgb).channels, 3);
  EXPECT_TRUE(std::isinf(psnr(g, rgb)));
}

TEST(ImageMetrics, BadInput) {
  const Image8 a = noise(20, 20, 3, 9);
  EXPECT_THROW(compare_image_quality(a, noise(21, 20, 3, 9)), std::invalid_argument);
  EXPECT_THROW(compare_image_quality(noise(10, 20, 3, 9), noise(10, 20, 3, 9)),
               std::invalid_argument);
  Image8 broken = a;
  broken.pixels.pop_back();
  EXPECT_THROW(compare_image_quality(a, broken), std::invalid_argument);
  EXPECT_THROW(compare_image_quality(Image8{}, a), std::invalid_argument);
  const Image8 small_mask = image(10, 10, 1, 255);
  EXPECT_THROW(compare_image_quality(a, a, &small_mask), std::invalid_argument);
  const Image8 empty_mask = image(20, 20, 1, 0);
  EXPECT_THROW(compare_image_quality(a, a, &empty_mask), std::invalid_argument);
  Image8 corner = image(20, 20, 1, 0);
  corner.pixels[0] = 255;  // a pixel inside, but no window centre
  EXPECT_THROW(compare_image_quality(a, a, &corner), std::invalid_argument);
}

}  // namespace
}  // namespace ss
