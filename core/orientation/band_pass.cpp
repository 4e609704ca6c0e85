#include "core/orientation/band_pass.hpp"

#include "core/memory/huge_pages.hpp"
#include "core/simd/simd_level.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ss {

namespace {

// n floats whose pages are advised to be huge before they are first touched: under
// virtualisation the 4 KiB page faults of a fresh 16 MB plane cost more than filling it.
std::vector<float> fresh_plane(std::size_t n) {
  std::vector<float> v;
  v.reserve(n);
  advise_huge_pages(v.data(), n * sizeof(float));
  v.resize(n);
  return v;
}

void check_image(const FloatImage& image, const char* what) {
  if (image.width <= 0 || image.height <= 0)
    throw std::invalid_argument(std::string(what) + ": empty image");
  if (image.pixels.size() != image.pixel_count())
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(image.pixels.size()) +
                                " samples for a " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " image");
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    if (!std::isfinite(image.pixels[i]))
      throw std::invalid_argument(std::string(what) + ": non-finite sample at pixel (" +
                                  std::to_string(i % image.width) + ", " +
                                  std::to_string(i / image.width) + ")");
}

// One output row of a separable blur: the vertical pass into `column`, then the horizontal pass
// over `padded` (the row extended by r samples on each side). Each pass streams over whole rows,
// one tap at a time; the loops over x carry no dependence, so they vectorise. (Instruction sets
// that fuse multiply-adds round differently, by an ulp of double.)
__attribute__((always_inline)) inline void blur_row_body(const FloatImage& in, int y,
                                                         const std::vector<double>& w,
                                                         double* column, double* padded,
                                                         double* out) {
  const int width = in.width, r = static_cast<int>(w.size() / 2);
  const float* centre = in.pixels.data() + static_cast<std::size_t>(y) * width;
  for (int x = 0; x < width; ++x) column[x] = w[r] * centre[x];
  for (int k = 1; k <= r; ++k) {
    const float* up = in.pixels.data() + static_cast<std::size_t>(std::max(y - k, 0)) * width;
    const float* down =
        in.pixels.data() + static_cast<std::size_t>(std::min(y + k, in.height - 1)) * width;
    const double wk = w[r + k];
    for (int x = 0; x < width; ++x)
      column[x] += wk * (static_cast<double>(up[x]) + static_cast<double>(down[x]));
  }
  for (int i = 0; i < r; ++i) {
    padded[i] = column[0];
    padded[r + width + i] = column[width - 1];
  }
  for (int x = 0; x < width; ++x) padded[r + x] = column[x];
  for (int x = 0; x < width; ++x) out[x] = w[r] * padded[x + r];
  for (int k = 1; k <= r; ++k) {
    const double wk = w[r + k];
    const double* left = padded + r - k;
    const double* right = padded + r + k;
    for (int x = 0; x < width; ++x) out[x] += wk * (left[x] + right[x]);
  }
}

void blur_row_sse2(const FloatImage& in, int y, const std::vector<double>& w, double* column,
                   double* padded, double* out) {
  blur_row_body(in, y, w, column, padded, out);
}
__attribute__((target("avx2,fma"))) void blur_row_avx2(const FloatImage& in, int y,
                                                       const std::vector<double>& w, double* column,
                                                       double* padded, double* out) {
  blur_row_body(in, y, w, column, padded, out);
}
__attribute__((target("avx512f,avx512dq,avx512vl,avx512bw,avx2,fma"))) void blur_row_avx512(
    const FloatImage& in, int y, const std::vector<double>& w, double* column, double* padded,
    double* out) {
  blur_row_body(in, y, w, column, padded, out);
}

using BlurRow = void (*)(const FloatImage&, int, const std::vector<double>&, double*, double*,
                         double*);

BlurRow blur_row_function() {
  switch (detected_simd_level()) {
    case SimdLevel::Avx512:
      return blur_row_avx512;
    case SimdLevel::Avx2:
      return blur_row_avx2;
    default:
      return blur_row_sse2;
  }
}

template <typename F>
void for_rows(int height, int threads, F&& body) {
  auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, height, 16),
                      [&](const tbb::blocked_range<int>& rows) { body(rows.begin(), rows.end()); });
  };
  if (threads > 0) {
    tbb::task_arena arena(threads);
    arena.execute(run);
  } else {
    run();
  }
}

}  // namespace

FloatImage grey_image(const RgbImage& rgb) {
  if (rgb.width <= 0 || rgb.height <= 0) throw std::invalid_argument("grey_image: empty image");
  if (rgb.pixels.size() != 3 * rgb.pixel_count())
    throw std::invalid_argument("grey_image: " + std::to_string(rgb.pixels.size()) +
                                " samples for a " + std::to_string(rgb.width) + "x" +
                                std::to_string(rgb.height) + " RGB image");
  FloatImage grey{rgb.width, rgb.height, fresh_plane(rgb.pixel_count())};
  for (std::size_t i = 0; i < grey.pixels.size(); ++i) {
    const float* p = &rgb.pixels[3 * i];
    grey.pixels[i] = static_cast<float>(0.2989 * p[0] + 0.5870 * p[1] + 0.1140 * p[2]);
  }
  return grey;
}

std::vector<double> gaussian_weights(double sigma) {
  if (!(sigma > 0.0) || !std::isfinite(sigma))
    throw std::invalid_argument("gaussian_weights: sigma must be positive");
  const int r = static_cast<int>(4.0 * sigma + 0.5);
  std::vector<double> w(2 * r + 1);
  double sum = 0.0;
  for (int i = -r; i <= r; ++i) sum += w[i + r] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (double& v : w) v /= sum;
  return w;
}

std::vector<double> gaussian_blur(const FloatImage& image, double sigma) {
  check_image(image, "gaussian_blur");
  const std::vector<double> w = gaussian_weights(sigma);
  const int r = static_cast<int>(w.size() / 2);
  const BlurRow blur_row = blur_row_function();
  std::vector<double> out(image.pixel_count());
  for_rows(image.height, 0, [&](int y0, int y1) {
    std::vector<double> column(image.width), padded(image.width + 2 * r);
    for (int y = y0; y < y1; ++y)
      blur_row(image, y, w, column.data(), padded.data(),
               out.data() + static_cast<std::size_t>(y) * image.width);
  });
  return out;
}

FloatImage band_pass(const FloatImage& grey, int threads) {
  check_image(grey, "band_pass");
  const std::vector<double> w_low = gaussian_weights(kBandPassLowSigma);
  const std::vector<double> w_high = gaussian_weights(kBandPassHighSigma);
  const int r = static_cast<int>(std::max(w_low.size(), w_high.size()) / 2);
  const BlurRow blur_row = blur_row_function();
  FloatImage out{grey.width, grey.height, fresh_plane(grey.pixel_count())};
  for_rows(grey.height, threads, [&](int y0, int y1) {
    const std::size_t w = grey.width;
    std::vector<double> column(w), padded(w + 2 * r), low(w), high(w);
    for (int y = y0; y < y1; ++y) {
      blur_row(grey, y, w_low, column.data(), padded.data(), low.data());
      blur_row(grey, y, w_high, column.data(), padded.data(), high.data());
      float* dst = out.pixels.data() + y * w;
      for (std::size_t x = 0; x < w; ++x) dst[x] = static_cast<float>(low[x] - high[x]);
    }
  });
  return out;
}

}  // namespace ss
