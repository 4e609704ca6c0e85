#include "core/metrics/image_metrics.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace ss {

namespace {

constexpr int kWindow = 11;
constexpr int kRadius = kWindow / 2;
constexpr double kSigma = 1.5;
constexpr double kPeak = 255.0;
constexpr double kC1 = (0.01 * kPeak) * (0.01 * kPeak);
constexpr double kC2 = (0.03 * kPeak) * (0.03 * kPeak);

void check_image(const Image8& im, const char* what) {
  if (im.width <= 0 || im.height <= 0 || im.channels < 1 || im.channels > 4)
    throw std::invalid_argument(std::string(what) + " image is empty or has a bad channel count");
  if (im.pixels.size() != im.expected_size())
    throw std::invalid_argument(std::string(what) + " image has " +
                                std::to_string(im.pixels.size()) + " values for " +
                                std::to_string(im.width) + "x" + std::to_string(im.height) + "x" +
                                std::to_string(im.channels));
}

// The planes compared: grey, luminance or R, G, B, as doubles.
std::vector<std::vector<double>> planes(const Image8& im, bool grey, ImageChannels channels) {
  const std::size_t n = static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height);
  const int c = im.channels;
  const auto value = [&](std::size_t p, int ch) {
    const int src = c >= 3 ? ch : 0;  // grey replicated
    return static_cast<double>(
        im.pixels[p * static_cast<std::size_t>(c) + static_cast<std::size_t>(src)]);
  };
  if (grey) {
    std::vector<double> g(n);
    for (std::size_t p = 0; p < n; ++p) g[p] = value(p, 0);
    return {g};
  }
  if (channels == ImageChannels::Luminance) {
    std::vector<double> y(n);
    for (std::size_t p = 0; p < n; ++p)
      y[p] = 0.2989 * value(p, 0) + 0.5870 * value(p, 1) + 0.1140 * value(p, 2);
    return {y};
  }
  std::vector<std::vector<double>> rgb(3, std::vector<double>(n));
  for (std::size_t p = 0; p < n; ++p)
    for (int ch = 0; ch < 3; ++ch) rgb[static_cast<std::size_t>(ch)][p] = value(p, ch);
  return rgb;
}

std::array<double, kWindow> gaussian_window() {
  std::array<double, kWindow> w{};
  double sum = 0;
  for (int i = 0; i < kWindow; ++i) {
    const double x = i - kRadius;
    w[static_cast<std::size_t>(i)] = std::exp(-x * x / (2 * kSigma * kSigma));
    sum += w[static_cast<std::size_t>(i)];
  }
  for (double& v : w) v /= sum;
  return w;
}

// Separable 'valid' filtering of a plane by the 11-tap Gaussian in x then y.
std::vector<double> filter_valid(const std::vector<double>& in, int width, int height) {
  static const std::array<double, kWindow> w = gaussian_window();
  const int ow = width - kWindow + 1, oh = height - kWindow + 1;
  std::vector<double> rows(static_cast<std::size_t>(ow) * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < ow; ++x) {
      double s = 0;
      const double* p = in.data() + static_cast<std::size_t>(y) * width + x;
      for (int k = 0; k < kWindow; ++k) s += w[static_cast<std::size_t>(k)] * p[k];
      rows[static_cast<std::size_t>(y) * ow + x] = s;
    }
  std::vector<double> out(static_cast<std::size_t>(ow) * static_cast<std::size_t>(oh));
  for (int y = 0; y < oh; ++y)
    for (int x = 0; x < ow; ++x) {
      double s = 0;
      for (int k = 0; k < kWindow; ++k)
        s += w[static_cast<std::size_t>(k)] * rows[static_cast<std::size_t>(y + k) * ow + x];
      out[static_cast<std::size_t>(y) * ow + x] = s;
    }
  return out;
}

}  // namespace

std::vector<double> ssim_map(const std::vector<double>& a, const std::vector<double>& b, int width,
                             int height) {
  if (width < kWindow || height < kWindow)
    throw std::invalid_argument("ssim: images must be at least 11 x 11 pixels, got " +
                                std::to_string(width) + " x " + std::to_string(height));
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (a.size() != n || b.size() != n) throw std::invalid_argument("ssim: plane of the wrong size");
  std::vector<double> aa(n), bb(n), ab(n);
  for (std::size_t i = 0; i < n; ++i) {
    aa[i] = a[i] * a[i];
    bb[i] = b[i] * b[i];
    ab[i] = a[i] * b[i];
  }
  const std::vector<double> ma = filter_valid(a, width, height),
                            mb = filter_valid(b, width, height);
  const std::vector<double> saa = filter_valid(aa, width, height),
                            sbb = filter_valid(bb, width, height),
                            sab = filter_valid(ab, width, height);
  std::vector<double> map(ma.size());
  for (std::size_t i = 0; i < map.size(); ++i) {
    const double va = saa[i] - ma[i] * ma[i], vb = sbb[i] - mb[i] * mb[i],
                 cov = sab[i] - ma[i] * mb[i];
    map[i] = ((2 * ma[i] * mb[i] + kC1) * (2 * cov + kC2)) /
             ((ma[i] * ma[i] + mb[i] * mb[i] + kC1) * (va + vb + kC2));
  }
  return map;
}

ImageQuality compare_image_quality(const Image8& reference, const Image8& test, const Image8* mask,
                                   ImageChannels channels) {
  check_image(reference, "reference");
  check_image(test, "test");
  if (reference.width != test.width || reference.height != test.height)
    throw std::invalid_argument("images differ in size: " + std::to_string(reference.width) + "x" +
                                std::to_string(reference.height) + " and " +
                                std::to_string(test.width) + "x" + std::to_string(test.height));
  const int W = reference.width, H = reference.height;
  if (W < kWindow || H < kWindow)
    throw std::invalid_argument("images must be at least 11 x 11 pixels for SSIM, got " +
                                std::to_string(W) + " x " + std::to_string(H));
  const std::size_t n = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
  std::vector<std::uint8_t> inside(n, 1);
  if (mask) {
    check_image(*mask, "mask");
    if (mask->width != W || mask->height != H)
      throw std::invalid_argument("the mask is " + std::to_string(mask->width) + "x" +
                                  std::to_string(mask->height) + ", the images " +
                                  std::to_string(W) + "x" + std::to_string(H));
    for (std::size_t p = 0; p < n; ++p)
      inside[p] = mask->pixels[p * static_cast<std::size_t>(mask->channels)] > 127;
  }
  const bool grey = reference.channels <= 2 && test.channels <= 2;
  const auto pa = planes(reference, grey, channels);
  const auto pb = planes(test, grey, channels);

  ImageQuality q;
  q.channels = static_cast<int>(pa.size());
  double sq = 0;
  for (std::size_t p = 0; p < n; ++p) {
    if (!inside[p]) continue;
    ++q.pixels;
    for (std::size_t c = 0; c < pa.size(); ++c) {
      const double d = pa[c][p] - pb[c][p];
      sq += d * d;
    }
  }
  if (q.pixels == 0) throw std::invalid_argument("the mask leaves no pixel inside");
  q.mse = sq / (static_cast<double>(q.pixels) * static_cast<double>(pa.size()));
  q.psnr_db = q.mse == 0 ? std::numeric_limits<double>::infinity()
                         : 10.0 * std::log10(kPeak * kPeak / q.mse);

  const int ow = W - kWindow + 1, oh = H - kWindow + 1;
  double total = 0;
  for (std::size_t c = 0; c < pa.size(); ++c) {
    const std::vector<double> map = ssim_map(pa[c], pb[c], W, H);
    double sum = 0;
    std::size_t count = 0;
    for (int y = 0; y < oh; ++y)
      for (int x = 0; x < ow; ++x) {
        if (!inside[static_cast<std::size_t>(y + kRadius) * W + (x + kRadius)]) continue;
        sum += map[static_cast<std::size_t>(y) * ow + x];
        ++count;
      }
    if (count == 0)
      throw std::invalid_argument(
          "the mask leaves no SSIM window centre inside (a window needs "
          "5 pixels of image on every side)");
    q.windows = count;
    total += sum / static_cast<double>(count);
  }
  q.ssim = total / static_cast<double>(pa.size());
  return q;
}

double psnr(const Image8& reference, const Image8& test, const Image8* mask,
            ImageChannels channels) {
  return compare_image_quality(reference, test, mask, channels).psnr_db;
}

double ssim(const Image8& reference, const Image8& test, const Image8* mask,
            ImageChannels channels) {
  return compare_image_quality(reference, test, mask, channels).ssim;
}

}  // namespace ss
