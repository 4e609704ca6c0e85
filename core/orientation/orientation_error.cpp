#include "core/orientation/orientation_error.hpp"

#include "core/synthetic/capture_render.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ss {

double orientation_distance(double a, double b) {
  if (!std::isfinite(a) || !std::isfinite(b)) return std::numeric_limits<double>::quiet_NaN();
  const double d = std::fmod(std::abs(a - b), M_PI);
  return std::min(d, M_PI - d);
}

OrientationError orientation_error(std::span<const float> direction,
                                   std::span<const std::uint8_t> bins, int width, int height,
                                   std::span<const std::uint8_t> mask) {
  if (width < 1 || height < 1)
    throw std::invalid_argument("orientation_error: size " + std::to_string(width) + " x " +
                                std::to_string(height) + " is not positive");
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const auto check = [&](std::size_t got, const char* what) {
    if (got != n)
      throw std::invalid_argument(std::string("orientation_error: ") + what + " has " +
                                  std::to_string(got) + " values, expected " + std::to_string(n) +
                                  " (" + std::to_string(width) + " x " + std::to_string(height) +
                                  ")");
  };
  check(direction.size(), "direction image");
  check(bins.size(), "orientation bins");
  if (!mask.empty()) check(mask.size(), "mask");

  OrientationError out;
  out.width = width;
  out.height = height;
  out.error.assign(n, std::numeric_limits<float>::quiet_NaN());
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (bins[i] > 179)
      throw std::invalid_argument("orientation_error: bin " + std::to_string(bins[i]) +
                                  " at pixel (" + std::to_string(i % width) + ", " +
                                  std::to_string(i / width) + ") is above 179");
    if (!mask.empty() && mask[i] <= 127) continue;
    if (!std::isfinite(direction[i])) continue;
    const double e = orientation_distance(direction[i], bins[i] * (M_PI / 180.0));
    out.error[i] = static_cast<float>(e);
    sum += e;
    ++out.count;
  }
  if (out.count > 0) out.mean = sum / static_cast<double>(out.count);
  return out;
}

std::vector<float> strand_direction_image(const Camera& camera, const StrandSetData& strands,
                                          const MeshData* occluder, float strand_width,
                                          int samples) {
  synthetic::CaptureRenderOptions options;
  options.strand_width = strand_width;
  options.samples = samples;
  return synthetic::render_strand_directions(camera, occluder, strands, options).direction;
}

}  // namespace ss
