#include "core/io/orientation_map_file.hpp"

#include "core/io/file_error.hpp"
#include "core/io/image_file.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ss {

namespace fs = std::filesystem;

namespace {

void check_map(const fs::path& path, const OrientationMap& map, bool need_bins,
               bool need_variance) {
  if (map.width <= 0 || map.height <= 0) throw FileError(path, "cannot write an empty map");
  const std::size_t n = map.pixel_count();
  if ((need_bins && map.bins.size() != n) || (need_variance && map.variance.size() != n))
    throw FileError(path, "map arrays disagree with its size " + std::to_string(map.width) + "x" +
                              std::to_string(map.height));
  if (need_bins)
    for (std::size_t i = 0; i < n; ++i)
      if (map.bins[i] >= kOrientationBins)
        throw FileError(path, "bin " + std::to_string(map.bins[i]) + " at pixel (" +
                                  std::to_string(i % map.width) + ", " +
                                  std::to_string(i / map.width) + ") is not in 0..179");
}

std::string pixel_text(std::size_t i, int width) {
  return "(" + std::to_string(i % width) + ", " + std::to_string(i / width) + ")";
}

}  // namespace

void write_orientation_png(const fs::path& path, const OrientationMap& map) {
  check_map(path, map, true, false);
  write_png(path, Image8{map.width, map.height, 1, map.bins});
}

void write_variance_tiff(const fs::path& path, const OrientationMap& map) {
  check_map(path, map, false, true);
  write_float_tiff(path, FloatImage{map.width, map.height, map.variance});
}

Image8 orientation_preview(const OrientationMap& map) {
  try {
    check_map("orientation preview", map, true, true);
  } catch (const FileError& e) {
    throw std::invalid_argument(e.what());
  }
  const std::size_t n = map.pixel_count();
  std::vector<float> log_conf;
  log_conf.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (map.variance[i] < kMaskedVariance)
      log_conf.push_back(-2.0f * std::log(std::max(map.variance[i], 1e-30f)));
  float lo = 0.0f, hi = 0.0f;
  if (!log_conf.empty()) {
    auto pick = [&](double q) {
      const std::size_t k = static_cast<std::size_t>(q * static_cast<double>(log_conf.size() - 1));
      std::nth_element(log_conf.begin(), log_conf.begin() + k, log_conf.end());
      return log_conf[k];
    };
    lo = pick(0.02);
    hi = pick(0.98);
  }
  Image8 out{map.width, map.height, 3, std::vector<std::uint8_t>(3 * n, 0)};
  for (std::size_t i = 0; i < n; ++i) {
    const float var = map.variance[i];
    if (!(var < kMaskedVariance)) continue;
    const float lc = -2.0f * std::log(std::max(var, 1e-30f));
    const float v = hi > lo ? std::clamp((lc - lo) / (hi - lo), 0.0f, 1.0f) : 1.0f;
    // HSV with S = 1: hue sector of the half-turn angle.
    const float h = static_cast<float>(map.bins[i]) / kOrientationBins * 6.0f;
    const int sector = static_cast<int>(h) % 6;
    const float f = h - std::floor(h);
    const float rgb[6][3] = {{1, f, 0},     {1 - f, 1, 0}, {0, 1, f},
                             {0, 1 - f, 1}, {f, 0, 1},     {1, 0, 1 - f}};
    for (int c = 0; c < 3; ++c)
      out.pixels[3 * i + c] = static_cast<std::uint8_t>(std::lround(255.0f * v * rgb[sector][c]));
  }
  return out;
}

void write_orientation_preview(const fs::path& path, const OrientationMap& map) {
  check_map(path, map, true, true);
  write_png(path, orientation_preview(map));
}

OrientationMap read_orientation_png(const fs::path& path) {
  const Image8 image = read_png8(path);
  if (image.channels != 1)
    throw FileError(path, "expected an 8-bit grey orientation PNG, found " +
                              std::to_string(image.channels) + " channels");
  OrientationMap map;
  map.width = image.width;
  map.height = image.height;
  map.bins = image.pixels;
  for (std::size_t i = 0; i < map.bins.size(); ++i)
    if (map.bins[i] >= kOrientationBins)
      throw FileError(path, "value " + std::to_string(map.bins[i]) + " at pixel " +
                                pixel_text(i, map.width) +
                                " is not an orientation bin (0..179 degrees)");
  return map;
}

OrientationMap read_orientation_map(const fs::path& orientation_png,
                                    const fs::path& variance_tiff) {
  OrientationMap map = read_orientation_png(orientation_png);
  const FloatImage var = read_float_tiff(variance_tiff);
  if (var.width != map.width || var.height != map.height)
    throw FileError(variance_tiff,
                    "variance is " + std::to_string(var.width) + "x" + std::to_string(var.height) +
                        ", the orientation map " + orientation_png.string() + " is " +
                        std::to_string(map.width) + "x" + std::to_string(map.height));
  for (std::size_t i = 0; i < var.pixels.size(); ++i)
    if (!std::isfinite(var.pixels[i]) || var.pixels[i] < 0.0f)
      throw FileError(variance_tiff, "variance " + std::to_string(var.pixels[i]) + " at pixel " +
                                         pixel_text(i, var.width) +
                                         " is not a finite non-negative number");
  map.variance = var.pixels;
  return map;
}

}  // namespace ss
