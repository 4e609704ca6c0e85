#include "core/orientation/orientation_direct.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace ss {

namespace {

constexpr int kPatch = 2 * kGaborMaxHalfSize + 1;

int wrap(int i, int n) {
  const int m = i % n;
  return m < 0 ? m + n : m;
}

// The band around (x, y), 17x17, periodic, in double.
void gather_patch(const FloatImage& band, int x, int y, double* patch) {
  for (int dy = -kGaborMaxHalfSize; dy <= kGaborMaxHalfSize; ++dy) {
    const float* row =
        band.pixels.data() + static_cast<std::size_t>(wrap(y + dy, band.height)) * band.width;
    for (int dx = -kGaborMaxHalfSize; dx <= kGaborMaxHalfSize; ++dx)
      patch[(dy + kGaborMaxHalfSize) * kPatch + dx + kGaborMaxHalfSize] =
          row[wrap(x + dx, band.width)];
  }
}

std::array<double, kOrientationBins> responses_of_patch(const double* patch) {
  std::array<double, kOrientationBins> r{};
  const auto& bank = gabor_bank();
  for (int b = 0; b < kOrientationBins; ++b) {
    const GaborKernel& k = bank[b];
    double sum = 0.0;
    std::size_t i = 0;
    for (int dy = -k.half_height; dy <= k.half_height; ++dy) {
      const double* row = patch + (dy + kGaborMaxHalfSize) * kPatch + kGaborMaxHalfSize;
      for (int dx = -k.half_width; dx <= k.half_width; ++dx) sum += k.values[i++] * row[dx];
    }
    r[b] = sum;
  }
  return r;
}

void check_band(const FloatImage& band, const MaskImage* mask) {
  if (band.width <= 0 || band.height <= 0)
    throw std::invalid_argument("orientation map: empty image");
  if (band.pixels.size() != band.pixel_count())
    throw std::invalid_argument("orientation map: " + std::to_string(band.pixels.size()) +
                                " samples for a " + std::to_string(band.width) + "x" +
                                std::to_string(band.height) + " image");
  if (mask && (mask->width != band.width || mask->height != band.height ||
               mask->pixels.size() != mask->pixel_count()))
    throw std::invalid_argument("orientation map: the mask is " + std::to_string(mask->width) +
                                "x" + std::to_string(mask->height) + ", the image " +
                                std::to_string(band.width) + "x" + std::to_string(band.height));
}

}  // namespace

std::array<double, kOrientationBins> orientation_responses(const FloatImage& band, int x, int y) {
  check_band(band, nullptr);
  if (x < 0 || y < 0 || x >= band.width || y >= band.height)
    throw std::out_of_range("orientation_responses: pixel (" + std::to_string(x) + ", " +
                            std::to_string(y) + ") is outside the image");
  double patch[kPatch * kPatch];
  gather_patch(band, x, y, patch);
  return responses_of_patch(patch);
}

double orientation_variance(const std::array<double, kOrientationBins>& f, int a) {
  double sum = 0.0, weighted = 0.0;
  for (int b = 0; b < kOrientationBins; ++b) {
    int d = std::abs(a - b);
    d = std::min(d, kOrientationBins - d);
    const double rad = d * std::numbers::pi / kOrientationBins;
    sum += f[b];
    weighted += f[b] * rad * rad;
  }
  return sum > 0.0 ? weighted / sum : kMaskedVariance;
}

OrientationMap orientation_map_direct(const FloatImage& band, const MaskImage* mask, bool keep_peak,
                                      int threads) {
  check_band(band, mask);
  for (float v : band.pixels)
    if (!std::isfinite(v)) throw std::invalid_argument("orientation map: non-finite sample");
  OrientationMap map;
  map.width = band.width;
  map.height = band.height;
  map.bins.assign(map.pixel_count(), 0);
  map.variance.assign(map.pixel_count(), kMaskedVariance);
  if (keep_peak) map.peak.assign(map.pixel_count(), 0.0f);
  auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, band.height),
                      [&](const tbb::blocked_range<int>& rows) {
                        double patch[kPatch * kPatch];
                        for (int y = rows.begin(); y < rows.end(); ++y)
                          for (int x = 0; x < band.width; ++x) {
                            const std::size_t i = static_cast<std::size_t>(y) * band.width + x;
                            if (mask && !mask->inside(x, y)) continue;
                            gather_patch(band, x, y, patch);
                            std::array<double, kOrientationBins> f = responses_of_patch(patch);
                            int best = 0;
                            for (int b = 0; b < kOrientationBins; ++b) {
                              f[b] = std::abs(f[b]);
                              if (f[b] > f[best]) best = b;
                            }
                            map.bins[i] = static_cast<std::uint8_t>(best);
                            map.variance[i] = static_cast<float>(orientation_variance(f, best));
                            if (keep_peak) map.peak[i] = static_cast<float>(f[best]);
                          }
                      });
  };
  if (threads > 0) {
    tbb::task_arena arena(threads);
    arena.execute(run);
  } else {
    run();
  }
  return map;
}

}  // namespace ss
