#include "core/scan/hair_region.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ss::scan {

namespace {

// Otsu's threshold on a histogram of `values`: returns the threshold and the two class means.
struct OtsuSplit {
  float threshold = 0, low_mean = 0, high_mean = 0;
  bool valid = false;
};

OtsuSplit otsu(const std::vector<float>& values) {
  OtsuSplit out;
  if (values.size() < 2) return out;
  const auto [lo_it, hi_it] = std::minmax_element(values.begin(), values.end());
  const float lo = *lo_it, hi = *hi_it;
  if (!(hi > lo)) return out;
  constexpr int bins = 256;
  std::vector<double> count(bins, 0), sum(bins, 0);
  const float scale = bins / (hi - lo);
  for (float s : values) {
    const int b = std::min(bins - 1, int((s - lo) * scale));
    count[b] += 1;
    sum[b] += s;
  }
  const double total = double(values.size());
  double total_sum = 0;
  for (double s : sum) total_sum += s;
  double w0 = 0, s0 = 0, best = -1;
  for (int b = 0; b + 1 < bins; ++b) {
    w0 += count[b];
    s0 += sum[b];
    const double w1 = total - w0;
    if (w0 == 0 || w1 == 0) continue;
    const double m0 = s0 / w0, m1 = (total_sum - s0) / w1;
    const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (between > best) {
      best = between;
      out.threshold = lo + float(b + 1) / scale;
      out.low_mean = float(m0);
      out.high_mean = float(m1);
      out.valid = true;
    }
  }
  return out;
}

// Binary erosion (or dilation) of `mask` over the pixels in `domain`, 8-neighbourhood, one step.
// Outside the domain counts as not set for erosion, so hair cannot grow off the mesh.
std::vector<std::uint8_t> morph(const std::vector<std::uint8_t>& mask,
                                const std::vector<std::uint8_t>& domain, int w, int h, bool erode) {
  std::vector<std::uint8_t> out(mask.size(), 0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int i = v * w + u;
      if (!domain[i]) continue;
      bool all = true, any = false;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          const bool set =
              uu >= 0 && vv >= 0 && uu < w && vv < h && domain[vv * w + uu] && mask[vv * w + uu];
          const bool inside = uu >= 0 && vv >= 0 && uu < w && vv < h && domain[vv * w + uu];
          if (inside) {
            all = all && set;
            any = any || set;
          }
        }
      out[i] = erode ? (mask[i] && all) : (mask[i] || any);
    }
  return out;
}

// Connected components (8-neighbourhood) of pixels with mask == value inside the domain; calls
// `visit(pixels, touches_image_or_domain_border)` for each.
template <class Visit>
void components(const std::vector<std::uint8_t>& mask, const std::vector<std::uint8_t>& domain,
                int w, int h, std::uint8_t value, Visit visit) {
  std::vector<std::uint8_t> seen(mask.size(), 0);
  std::vector<int> stack, pixels;
  for (int start = 0; start < w * h; ++start) {
    if (!domain[start] || mask[start] != value || seen[start]) continue;
    stack.assign(1, start);
    seen[start] = 1;
    pixels.clear();
    bool open = false;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      pixels.push_back(i);
      const int u = i % w, v = i / w;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          if (du == 0 && dv == 0) continue;
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= w || vv >= h) {
            open = true;
            continue;
          }
          const int j = vv * w + uu;
          if (!domain[j]) {
            open = true;
            continue;
          }
          if (mask[j] != value || seen[j]) continue;
          seen[j] = 1;
          stack.push_back(j);
        }
    }
    visit(pixels, open);
  }
}

}  // namespace

HairRegion detect_hair_region(const ViewMesh& mesh, const HairRegionOptions& options) {
  const std::size_t n = mesh.points.size();
  auto fail = [](const std::string& what) { throw std::invalid_argument("hair region: " + what); };
  if (mesh.depth_variance.size() != n || mesh.amplitude.size() != n || mesh.pixel.size() != n)
    fail("the mesh has " + std::to_string(n) + " points but " +
         std::to_string(mesh.depth_variance.size()) + " variances, " +
         std::to_string(mesh.amplitude.size()) + " amplitudes and " +
         std::to_string(mesh.pixel.size()) + " pixels");
  if (mesh.width <= 0 || mesh.height <= 0 || mesh.width > 1 << 15 || mesh.height > 1 << 15)
    fail("image size " + std::to_string(mesh.width) + "x" + std::to_string(mesh.height) +
         " is not usable");
  const int w = mesh.width, h = mesh.height;
  std::vector<int> vertex_at(std::size_t(w) * h, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const int p = mesh.pixel[i];
    if (p < 0 || p >= w * h)
      fail("vertex " + std::to_string(i) + " has pixel " + std::to_string(p) +
           " outside the image");
    if (vertex_at[p] >= 0)
      fail("vertices " + std::to_string(vertex_at[p]) + " and " + std::to_string(i) +
           " share pixel " + std::to_string(p));
    vertex_at[p] = int(i);
  }

  HairRegion out;
  out.hair.assign(n, 0);
  if (n == 0) return out;
  std::vector<float> score(n);
  for (std::size_t i = 0; i < n; ++i) {
    float var = mesh.depth_variance[i], amp = mesh.amplitude[i];
    if (!std::isfinite(var) || var < 0) var = 0;
    if (!std::isfinite(amp) || amp < 0) amp = 0;
    score[i] = std::log(var + options.variance_floor) -
               options.amplitude_weight * std::log(std::min(amp, 1.0f) + 1e-3f);
  }
  const OtsuSplit split = otsu(score);
  if (split.valid && split.high_mean - split.low_mean >= options.min_class_separation) {
    out.score_threshold = split.threshold;
  } else {
    out.used_fallback = true;
    // The fallback is on the variance alone, so it is written as a score of a vertex with the
    // sigma limit and full amplitude, and compared on the variance directly below.
    out.score_threshold =
        std::log(options.fallback_sigma * options.fallback_sigma + options.variance_floor) -
        options.amplitude_weight * std::log(1.0f + 1e-3f);
  }

  std::vector<std::uint8_t> domain(std::size_t(w) * h, 0), mask(std::size_t(w) * h, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int p = mesh.pixel[i];
    domain[p] = 1;
    if (out.used_fallback)
      mask[p] = mesh.depth_variance[i] > options.fallback_sigma * options.fallback_sigma;
    else
      mask[p] = score[i] > out.score_threshold;
  }
  for (int r = 0; r < options.opening_radius; ++r) mask = morph(mask, domain, w, h, true);
  for (int r = 0; r < options.opening_radius; ++r) mask = morph(mask, domain, w, h, false);
  components(mask, domain, w, h, 1, [&](const std::vector<int>& pixels, bool) {
    if (int(pixels.size()) < options.min_hair_pixels)
      for (int p : pixels) mask[p] = 0;
  });
  components(mask, domain, w, h, 0, [&](const std::vector<int>& pixels, bool open) {
    if (!open && int(pixels.size()) < options.min_hole_pixels)
      for (int p : pixels) mask[p] = 1;
  });
  for (std::size_t i = 0; i < n; ++i) {
    out.hair[i] = mask[mesh.pixel[i]];
    out.hair_vertices += out.hair[i];
  }
  return out;
}

HairRegion label_hair_region(ViewMesh& mesh, const HairRegionOptions& options) {
  HairRegion region = detect_hair_region(mesh, options);
  mesh.hair = region.hair;
  return region;
}

}  // namespace ss::scan
