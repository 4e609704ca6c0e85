#include "core/capture/capture_composite.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace ss {

Eigen::Vector3f orientation_hue(float angle) {
  float h = angle / std::numbers::pi_v<float>;
  h -= std::floor(h);
  Eigen::Vector3f c;
  const float offsets[3] = {0.f, 4.f, 2.f};
  for (int i = 0; i < 3; ++i) {
    const float k = std::fmod(h * 6.f + offsets[i], 6.f);
    c[i] = std::clamp(std::abs(k - 3.f) - 1.f, 0.f, 1.f);
  }
  return c;
}

Eigen::Vector3f heat_color(float t) {
  static const Eigen::Vector3f stops[] = {{0.00f, 0.00f, 0.02f},
                                          {0.34f, 0.06f, 0.43f},
                                          {0.73f, 0.21f, 0.33f},
                                          {0.97f, 0.55f, 0.04f},
                                          {0.99f, 1.00f, 0.64f}};
  t = std::clamp(std::isfinite(t) ? t : 1.f, 0.f, 1.f) * 4.f;
  const int i = std::min(static_cast<int>(t), 3);
  return stops[i] + (stops[i + 1] - stops[i]) * (t - static_cast<float>(i));
}

Eigen::Vector2f variance_display_range(const ImageLayerData& variance, const ImageLayerData* mask) {
  std::vector<float> values;
  values.reserve(variance.pixels.size());
  for (std::size_t i = 0; i < variance.pixels.size(); ++i) {
    if (mask && mask->pixels.size() == variance.pixels.size() && mask->pixels[i] <= 0.5f) continue;
    if (std::isfinite(variance.pixels[i])) values.push_back(variance.pixels[i]);
  }
  if (values.empty()) return {0.f, 1.f};
  auto at = [&](double q) {
    auto it = values.begin() + static_cast<std::ptrdiff_t>(q * (values.size() - 1));
    std::nth_element(values.begin(), it, values.end());
    return *it;
  };
  const float lo = at(0.02), hi = at(0.98);
  return {lo, hi > lo ? hi : lo + 1e-6f};
}

namespace {

void check_plane(std::size_t size, std::size_t expected, const char* what) {
  if (size != expected)
    throw std::invalid_argument(std::string(what) + " has " + std::to_string(size) +
                                " values, the camera image " + std::to_string(expected));
}

}  // namespace

Image8 compose_capture_view(const CaptureViewPlanes& p, const CaptureLayerToggles& t) {
  if (p.width <= 0 || p.height <= 0) throw std::invalid_argument("empty camera image");
  const std::size_t n = static_cast<std::size_t>(p.width) * p.height;
  if (p.photo) {
    if (p.photo->width != p.width || p.photo->height != p.height)
      throw std::invalid_argument("photograph is " + std::to_string(p.photo->width) + "x" +
                                  std::to_string(p.photo->height) + ", the camera " +
                                  std::to_string(p.width) + "x" + std::to_string(p.height));
    check_plane(p.photo->pixels.size(), n * p.photo->channels, "photograph");
  }
  for (auto [layer, name] : {std::pair{p.hair_mask, "hair mask"},
                             {p.orientation, "orientation"},
                             {p.variance, "variance"}})
    if (layer) check_plane(layer->pixels.size(), n, name);
  if (p.strand_angle) check_plane(p.strand_angle->size(), n, "strand directions");
  if (p.mesh_coverage) check_plane(p.mesh_coverage->size(), n, "mesh coverage");
  if (p.orientation_error) check_plane(p.orientation_error->size(), n, "orientation error");

  const Eigen::Vector2f var_range = p.variance && t.variance
                                        ? variance_display_range(*p.variance, p.hair_mask)
                                        : Eigen::Vector2f(0.f, 1.f);
  const float a = std::clamp(t.opacity, 0.f, 1.f);
  Image8 out{p.width, p.height, 3, std::vector<std::uint8_t>(n * 3)};
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * p.width + x;
      Eigen::Vector3f c(0.12f, 0.12f, 0.13f);
      if (p.photo && t.photo) {
        const std::uint8_t* s = &p.photo->pixels[i * p.photo->channels];
        c = p.photo->channels >= 3 ? Eigen::Vector3f(Eigen::Vector3f(s[0], s[1], s[2]) / 255.f)
                                   : Eigen::Vector3f(Eigen::Vector3f::Constant(s[0] / 255.f));
      }
      auto blend = [&](const Eigen::Vector3f& over, float alpha) { c += (over - c) * alpha; };
      const bool in_mask = !p.hair_mask || p.hair_mask->pixels[i] > 0.5f;
      if (p.hair_mask && t.hair_mask && in_mask) blend({0.20f, 0.85f, 0.35f}, a * 0.6f);
      if (p.orientation && t.orientation && in_mask)
        blend(orientation_hue(p.orientation->pixels[i]), a);
      if (p.variance && t.variance && in_mask)
        blend(heat_color((p.variance->pixels[i] - var_range[0]) / (var_range[1] - var_range[0])),
              a);
      if (p.orientation_error && t.error) {
        const float e = (*p.orientation_error)[i];
        if (std::isfinite(e)) {
          const float u = std::clamp(e / (0.5f * std::numbers::pi_v<float>), 0.f, 1.f);
          blend({u, 1.f - u, 0.1f}, a);
        }
      }
      if (p.strand_angle && t.strands) {
        const float s = (*p.strand_angle)[i];
        if (std::isfinite(s)) blend(orientation_hue(s), a);
      }
      if (p.mesh_coverage && t.silhouette) {
        // Outline: a covered pixel with an uncovered 4-neighbour.
        const auto& m = *p.mesh_coverage;
        auto covered = [&](int u, int v) {
          return u >= 0 && v >= 0 && u < p.width && v < p.height &&
                 m[static_cast<std::size_t>(v) * p.width + u] > 127;
        };
        if (covered(x, y) &&
            (!covered(x - 1, y) || !covered(x + 1, y) || !covered(x, y - 1) || !covered(x, y + 1)))
          c = {1.f, 0.85f, 0.2f};
      }
      for (int k = 0; k < 3; ++k)
        out.pixels[i * 3 + k] =
            static_cast<std::uint8_t>(std::lround(std::clamp(c[k], 0.f, 1.f) * 255.f));
    }
  return out;
}

std::optional<CapturePixelReadout> read_capture_pixel(const CaptureViewPlanes& p, int x, int y) {
  if (x < 0 || y < 0 || x >= p.width || y >= p.height) return std::nullopt;
  const std::size_t n = static_cast<std::size_t>(p.width) * p.height;
  const std::size_t i = static_cast<std::size_t>(y) * p.width + x;
  CapturePixelReadout r;
  r.x = x;
  r.y = y;
  if (p.photo && p.photo->width == p.width && p.photo->height == p.height &&
      p.photo->pixels.size() == n * p.photo->channels) {
    const std::uint8_t* s = &p.photo->pixels[i * p.photo->channels];
    r.rgb = p.photo->channels >= 3 ? Eigen::Vector3f(s[0], s[1], s[2])
                                   : Eigen::Vector3f(Eigen::Vector3f::Constant(s[0]));
  }
  if (p.hair_mask && p.hair_mask->pixels.size() == n) r.mask = p.hair_mask->pixels[i];
  constexpr float kDegrees = 180.f / std::numbers::pi_v<float>;
  if (p.orientation && p.orientation->pixels.size() == n)
    r.bin_degrees = static_cast<int>(std::lround(p.orientation->pixels[i] * kDegrees)) % 180;
  if (p.variance && p.variance->pixels.size() == n) {
    r.variance = p.variance->pixels[i];
    r.confidence = 1.f / (*r.variance * *r.variance);
  }
  if (p.strand_angle && p.strand_angle->size() == n && std::isfinite((*p.strand_angle)[i]))
    r.strand_degrees = (*p.strand_angle)[i] * kDegrees;
  if (p.orientation_error && p.orientation_error->size() == n &&
      std::isfinite((*p.orientation_error)[i]))
    r.error_degrees = (*p.orientation_error)[i] * kDegrees;
  return r;
}

}  // namespace ss
