// The fast orientation map against the direct one, the angle convention, masks and bad input.
#include "core/orientation/band_pass.hpp"
#include "core/orientation/orientation_direct.hpp"
#include "core/orientation/orientation_map.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

namespace ss {
namespace {

constexpr double kPi = std::numbers::pi;

// Parallel stripes whose strand direction is (sin theta, cos theta): intensity varies along the
// normal (cos theta, -sin theta), at the filters' frequency.
RgbImage stripes(int w, int h, double theta_deg, double noise, unsigned seed) {
  const double t = theta_deg * kPi / 180.0;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  RgbImage im{w, h, std::vector<float>(3 * static_cast<std::size_t>(w) * h)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double v = 128.0 +
                       80.0 * std::cos(2 * kPi * 0.23 * (x * std::cos(t) - y * std::sin(t))) +
                       noise * n(rng);
      float* p = &im.pixels[3 * (static_cast<std::size_t>(y) * w + x)];
      p[0] = p[1] = p[2] = static_cast<float>(std::clamp(v, 0.0, 255.0));
    }
  return im;
}

// Noise, two crossing sets of curved lines and a bright disc: every orientation, near-ties at the
// crossings, flat and steep parts.
FloatImage structured_band(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  RgbImage im{w, h, std::vector<float>(3 * static_cast<std::size_t>(w) * h)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double a = 0.02 * x + 0.3, b = 1.9 - 0.015 * y;
      double v = 110 + 40 * std::sin(0.9 * (x * std::cos(a) + y * std::sin(a))) +
                 35 * std::sin(1.3 * (x * std::cos(b) - y * std::sin(b))) + 12 * n(rng);
      if ((x - w / 3) * (x - w / 3) + (y - h / 2) * (y - h / 2) < 100) v += 60;
      float* p = &im.pixels[3 * (static_cast<std::size_t>(y) * w + x)];
      p[0] = static_cast<float>(v);
      p[1] = static_cast<float>(v * 0.9);
      p[2] = static_cast<float>(v * 0.8);
    }
  return band_pass(grey_image(im));
}

FloatImage noise_band(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 255.0f);
  FloatImage g{w, h, std::vector<float>(static_cast<std::size_t>(w) * h)};
  for (float& v : g.pixels) v = u(rng);
  return band_pass(g);
}

int circular_distance(int a, int b) {
  const int d = std::abs(a - b) % 180;
  return std::min(d, 180 - d);
}

std::vector<SimdLevel> simd_levels() {
  std::vector<SimdLevel> levels = {SimdLevel::Sse2};
  if (detected_simd_level() >= SimdLevel::Avx2) levels.push_back(SimdLevel::Avx2);
  if (detected_simd_level() >= SimdLevel::Avx512) levels.push_back(SimdLevel::Avx512);
  return levels;
}

struct Agreement {
  double same_fraction = 0.0;
  int unexplained = 0;  // disagreements where the direct method's best two differ by more
  double worst_variance_error = 0.0;
  std::string first_problem;
};

// The acceptance rule: where bins differ, the direct method's two best responses must be within
// `tie` relative; the variance, evaluated around the fast method's bin, within 1 %.
Agreement compare(const FloatImage& band, const OrientationMap& fast, const OrientationMap& direct,
                  double tie, const MaskImage* mask = nullptr) {
  Agreement a;
  std::size_t same = 0, counted = 0;
  for (int y = 0; y < band.height; ++y)
    for (int x = 0; x < band.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * band.width + x;
      if (mask && !mask->inside(x, y)) continue;
      ++counted;
      double expected_variance = direct.variance[i];
      if (fast.bins[i] == direct.bins[i]) {
        ++same;
      } else {
        std::array<double, kOrientationBins> f = orientation_responses(band, x, y);
        for (double& v : f) v = std::abs(v);
        std::array<double, kOrientationBins> sorted = f;
        std::sort(sorted.begin(), sorted.end(), std::greater<>());
        if (sorted[0] - sorted[1] > tie * sorted[0]) {
          ++a.unexplained;
          if (a.first_problem.empty())
            a.first_problem = "pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                              "): fast " + std::to_string(fast.bins[i]) + ", direct " +
                              std::to_string(direct.bins[i]) + ", relative gap " +
                              std::to_string((sorted[0] - sorted[1]) / sorted[0]);
        }
        expected_variance = orientation_variance(f, fast.bins[i]);
      }
      a.worst_variance_error =
          std::max(a.worst_variance_error,
                   std::abs(fast.variance[i] - expected_variance) / expected_variance);
    }
  a.same_fraction = static_cast<double>(same) / static_cast<double>(counted);
  return a;
}

TEST(OrientationMap, StripesGiveTheirAngle) {
  // 0 is vertical strands (stripes varying along x), 90 horizontal.
  for (double theta : {0.0, 17.0, 33.3, 45.0, 90.0, 123.0, 160.0, 179.4}) {
    const int expected = static_cast<int>(std::lround(theta)) % 180;
    for (double noise : {0.0, 6.0}) {
      const OrientationMap map = compute_orientation_map(stripes(64, 56, theta, noise, 3));
      ASSERT_EQ(map.bins.size(), 64u * 56u);
      // Away from the seam the periodic border makes of non-periodic stripes (the kernels reach
      // 8 pixels). A real (even) Gabor filter has no response where the stripes cross their
      // mean, so a few pixels there pick another bin, more of them with noise.
      int within = 0, interior = 0;
      std::array<int, 180> histogram{};
      for (int y = 10; y < 46; ++y)
        for (int x = 10; x < 54; ++x, ++interior) {
          within += circular_distance(map.bins[y * 64 + x], expected) <= 1;
          ++histogram[map.bins[y * 64 + x]];
        }
      EXPECT_GE(within, static_cast<int>((noise > 0 ? 0.85 : 0.97) * interior))
          << theta << " " << noise;
      const int mode = static_cast<int>(std::max_element(histogram.begin(), histogram.end()) -
                                        histogram.begin());
      EXPECT_LE(circular_distance(mode, expected), 1) << theta << " " << noise;
      EXPECT_LE(circular_distance(map.bins[28 * 64 + 32], expected), 1) << theta << " " << noise;
    }
  }
  // Clean vertical stripes: exactly bin 0, small variance; horizontal: bin 90.
  const OrientationMap v = compute_orientation_map(stripes(64, 64, 0.0, 0.0, 1));
  const OrientationMap h = compute_orientation_map(stripes(64, 64, 90.0, 0.0, 1));
  EXPECT_EQ(v.bins[32 * 64 + 32], 0);
  EXPECT_EQ(h.bins[32 * 64 + 32], 90);
  EXPECT_LT(v.variance[32 * 64 + 32], 0.2f);
}

TEST(OrientationMap, AgreesWithTheDirectMethod) {
  struct Case {
    FloatImage band;
    int tile;
  };
  std::vector<Case> cases;
  cases.push_back({structured_band(96, 80, 1), 128});
  cases.push_back({structured_band(61, 47, 2), 16});  // odd sizes, partial tiles and blocks
  cases.push_back({noise_band(70, 33, 3), 32});
  cases.push_back({structured_band(20, 12, 4), 128});  // smaller than the kernels: wrap wraps
  for (const Case& c : cases) {
    const OrientationMap direct = orientation_map_direct(c.band);
    for (SimdLevel level : simd_levels()) {
      OrientationOptions o;
      o.tile_size = c.tile;
      o.simd = level;
      const OrientationMap fast = orientation_map_from_band(c.band, o);
      const Agreement a = compare(c.band, fast, direct, 1e-4);
      const std::string where = std::to_string(c.band.width) + "x" + std::to_string(c.band.height) +
                                " simd " + std::to_string(static_cast<int>(level));
      EXPECT_GE(a.same_fraction, 0.99) << where;
      EXPECT_EQ(a.unexplained, 0) << where << ": " << a.first_problem;
      EXPECT_LT(a.worst_variance_error, 0.01) << where;
      // In fact the variance is float-exact.
      EXPECT_LT(a.worst_variance_error, 1e-4) << where;
    }
  }
}

TEST(OrientationMap, ZeroTieToleranceReproducesTheDirectBins) {
  const FloatImage band = structured_band(96, 80, 7);
  const OrientationMap direct = orientation_map_direct(band);
  for (SimdLevel level : simd_levels()) {
    OrientationOptions o;
    o.tie_tolerance = 0.0;
    o.simd = level;
    const Agreement a = compare(band, orientation_map_from_band(band, o), direct, 1e-12);
    EXPECT_EQ(a.unexplained, 0) << static_cast<int>(level) << ": " << a.first_problem;
  }
}

// On a large image float rounding does reorder some nearly tied bins, and differently for each
// instruction set (FMA or not, vector widths). Settled runs (tie_tolerance 0) must give the
// direct method's bin at every pixel where any run disagrees with another; unsettled runs get
// some of those wrong. So this fails if settling or its margin stops working, and only the
// pixels where runs differ need the slow direct responses.
TEST(OrientationMap, SettlingFixesWhatRoundingReorders) {
  const FloatImage band = noise_band(512, 256, 21);
  std::vector<OrientationMap> settled, raw;
  for (SimdLevel level : simd_levels()) {
    OrientationOptions s, r;
    s.simd = r.simd = level;
    s.tie_tolerance = 0.0;
    r.settle_ties = false;
    settled.push_back(orientation_map_from_band(band, s));
    raw.push_back(orientation_map_from_band(band, r));
  }
  int checked = 0, raw_wrong = 0;
  for (int y = 0; y < band.height; ++y)
    for (int x = 0; x < band.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * band.width + x;
      bool differ = false;
      for (std::size_t l = 0; l < raw.size(); ++l)
        differ = differ || raw[l].bins[i] != raw[0].bins[i] || settled[l].bins[i] != raw[0].bins[i];
      if (!differ) continue;
      ++checked;
      std::array<double, kOrientationBins> f = orientation_responses(band, x, y);
      for (double& v : f) v = std::abs(v);
      const int best = static_cast<int>(std::max_element(f.begin(), f.end()) - f.begin());
      for (std::size_t l = 0; l < raw.size(); ++l) {
        EXPECT_LE((f[best] - f[settled[l].bins[i]]) / f[best], 1e-12) << x << ", " << y << " " << l;
        const double raw_gap = (f[best] - f[raw[l].bins[i]]) / f[best];
        raw_wrong += raw_gap > 1e-12;
        EXPECT_LE(raw_gap, 1e-4) << x << ", " << y;  // even unsettled, within the acceptance rule
      }
    }
  EXPECT_GT(checked, 0);
  if (raw.size() > 1) {
    EXPECT_GT(raw_wrong, 0);
  }
}

// The near-tie margin assumes the float responses are within orientation_float_error_bound() *
// max ||g|| * ||patch|| of the exact ones. Measure the error at the chosen bin of every pixel
// (without settling, so nothing hides it) and keep a factor of two in hand.
TEST(OrientationMap, FloatErrorStaysWellInsideTheAssumedBound) {
  double g2 = 0.0;
  for (const GaborKernel& k : gabor_bank()) {
    double s = 0.0;
    for (double v : k.values) s += v * v;
    g2 = std::max(g2, std::sqrt(s));
  }
  for (const FloatImage& band : {structured_band(80, 64, 11), noise_band(64, 48, 12)}) {
    for (SimdLevel level : simd_levels()) {
      OrientationOptions o;
      o.settle_ties = false;
      o.keep_peak = true;
      o.simd = level;
      const OrientationMap fast = orientation_map_from_band(band, o);
      double worst = 0.0;
      for (int y = 0; y < band.height; ++y)
        for (int x = 0; x < band.width; ++x) {
          double energy = 0.0;
          for (int dy = -8; dy <= 8; ++dy)
            for (int dx = -8; dx <= 8; ++dx) {
              const double v = band.at((x + dx + 8 * band.width) % band.width,
                                       (y + dy + 8 * band.height) % band.height);
              energy += v * v;
            }
          const std::size_t i = static_cast<std::size_t>(y) * band.width + x;
          const double exact = std::abs(orientation_responses(band, x, y)[fast.bins[i]]);
          worst = std::max(worst, std::abs(fast.peak[i] - exact) / (g2 * std::sqrt(energy)));
        }
      EXPECT_LT(worst, 0.5 * orientation_float_error_bound()) << static_cast<int>(level);
      // The check is not vacuous: rounding is there to be bounded.
      EXPECT_GT(worst, 0.01 * orientation_float_error_bound()) << static_cast<int>(level);
    }
  }
}

TEST(OrientationMap, PeakIsTheResponseAtTheBin) {
  const FloatImage band = structured_band(40, 30, 5);
  OrientationOptions o;
  o.keep_peak = true;
  const OrientationMap fast = orientation_map_from_band(band, o);
  const OrientationMap direct = orientation_map_direct(band, nullptr, true);
  ASSERT_EQ(fast.peak.size(), fast.pixel_count());
  for (std::size_t i = 0; i < fast.pixel_count(); ++i)
    if (fast.bins[i] == direct.bins[i]) {
      EXPECT_NEAR(fast.peak[i], direct.peak[i], 1e-5 * direct.peak[i]);
    }
  EXPECT_TRUE(orientation_map_from_band(band).peak.empty());
}

TEST(OrientationMap, MaskedPixelsGetBinZeroAndTheLargestVariance) {
  const FloatImage band = structured_band(70, 50, 8);
  MaskImage mask{70, 50, std::vector<std::uint8_t>(3500, 0)};
  for (int y = 0; y < 50; ++y)
    for (int x = 0; x < 70; ++x)
      mask.pixels[y * 70 + x] = (x - 35) * (x - 35) + (y - 25) * (y - 25) < 300 ? 255 : 0;
  mask.pixels[0] = 127;  // not inside
  mask.pixels[1] = 128;  // inside
  OrientationOptions o;
  o.mask = &mask;
  o.tile_size = 16;  // some tiles entirely outside
  const OrientationMap masked = orientation_map_from_band(band, o);
  const OrientationMap full = orientation_map_from_band(band);
  const OrientationMap direct = orientation_map_direct(band, &mask);
  for (std::size_t i = 0; i < mask.pixels.size(); ++i) {
    if (mask.pixels[i] > 127) {
      // The mask selects pixels; it does not change the responses of the others.
      EXPECT_EQ(masked.bins[i], full.bins[i]);
      EXPECT_EQ(masked.variance[i], full.variance[i]);
    } else {
      EXPECT_EQ(masked.bins[i], 0);
      EXPECT_EQ(masked.variance[i], kMaskedVariance);
      EXPECT_EQ(direct.variance[i], kMaskedVariance);
    }
  }
  EXPECT_NE(masked.variance[1], kMaskedVariance);
  const Agreement a = compare(band, masked, direct, 1e-4, &mask);
  EXPECT_EQ(a.unexplained, 0) << a.first_problem;
  EXPECT_FLOAT_EQ(kMaskedVariance, static_cast<float>(kPi * kPi / 4));
  // Every variance eq. 1 can give is below the masked value.
  for (float v : full.variance) EXPECT_LT(v, kMaskedVariance);
}

TEST(OrientationMap, ZeroImageHasNoResponse) {
  const FloatImage band{30, 20, std::vector<float>(600, 0.0f)};
  const OrientationMap fast = orientation_map_from_band(band);
  const OrientationMap direct = orientation_map_direct(band);
  for (std::size_t i = 0; i < 600; ++i) {
    EXPECT_EQ(fast.bins[i], 0);
    EXPECT_EQ(fast.variance[i], kMaskedVariance);
    EXPECT_EQ(direct.variance[i], kMaskedVariance);
  }
}

TEST(OrientationMap, ThreadsAndTilesDoNotChangeTheResult) {
  const FloatImage band = structured_band(150, 90, 6);
  OrientationOptions one;
  one.threads = 1;
  const OrientationMap a = orientation_map_from_band(band, one);
  for (int tile : {16, 64, 100, 4096}) {
    OrientationOptions o;
    o.threads = 2;
    o.tile_size = tile;
    const OrientationMap b = orientation_map_from_band(band, o);
    EXPECT_EQ(a.bins, b.bins) << tile;
    EXPECT_EQ(a.variance, b.variance) << tile;
  }
}

TEST(OrientationMap, ProgressAndCancel) {
  const FloatImage band = noise_band(128, 128, 2);
  OrientationOptions o;
  o.threads = 1;
  o.tile_size = 32;
  std::vector<double> seen;
  o.progress = [&](double f) {
    seen.push_back(f);
    return true;
  };
  orientation_map_from_band(band, o);
  ASSERT_FALSE(seen.empty());
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);
  int calls = 0;
  o.progress = [&](double) { return ++calls < 3; };
  EXPECT_THROW(orientation_map_from_band(band, o), OrientationCancelled);
  EXPECT_LT(calls, 16);
}

TEST(OrientationMap, RejectsBadInput) {
  const FloatImage band = noise_band(20, 10, 1);
  EXPECT_THROW(orientation_map_from_band(FloatImage{}), std::invalid_argument);
  EXPECT_THROW(orientation_map_from_band(FloatImage{3, 3, std::vector<float>(8)}),
               std::invalid_argument);
  FloatImage nan = band;
  nan.pixels[7] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(orientation_map_from_band(nan), std::invalid_argument);
  EXPECT_THROW(orientation_map_direct(nan), std::invalid_argument);
  const MaskImage small{10, 10, std::vector<std::uint8_t>(100, 255)};
  OrientationOptions o;
  o.mask = &small;
  try {
    orientation_map_from_band(band, o);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("10x10"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("20x10"), std::string::npos) << e.what();
  }
  EXPECT_THROW(orientation_map_direct(band, &small), std::invalid_argument);
  OrientationOptions bad_tile;
  bad_tile.tile_size = 8;
  EXPECT_THROW(orientation_map_from_band(band, bad_tile), std::invalid_argument);
  EXPECT_THROW(compute_orientation_map(RgbImage{2, 2, std::vector<float>(5)}),
               std::invalid_argument);
  EXPECT_THROW(orientation_responses(band, 20, 0), std::out_of_range);
}

}  // namespace
}  // namespace ss
