#include "core/scan/temporal_average.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ss::scan {

namespace {

std::string view_label(const TofView& view) {
  return "view '" + (view.name.empty() ? std::string("(unnamed)") : view.name) + "'";
}

}  // namespace

AverageImages average_view_images(const TofView& view, const TemporalAverageOptions& options) {
  const std::string label = view_label(view);
  check_intrinsics(view.intrinsics, "temporal average: " + label);
  if (view.frames.empty())
    throw std::invalid_argument("temporal average: " + label + " has no frames");
  if (!(options.min_share >= 0 && options.min_share <= 1))
    throw std::invalid_argument("temporal average: min_share must lie in [0, 1]");
  const int w = view.intrinsics.width, h = view.intrinsics.height;
  const std::size_t n = std::size_t(w) * h;
  for (std::size_t f = 0; f < view.frames.size(); ++f) {
    const TofFrame& frame = view.frames[f];
    if (frame.depth_m.size() != n || frame.amplitude.size() != n)
      throw std::invalid_argument("temporal average: " + label + " frame " + std::to_string(f) +
                                  " has " + std::to_string(frame.depth_m.size()) + " depth and " +
                                  std::to_string(frame.amplitude.size()) +
                                  " amplitude entries, the view's images have " +
                                  std::to_string(w) + "x" + std::to_string(h) + " pixels");
  }

  const std::size_t t = view.frames.size();
  const std::size_t min_count =
      std::max<std::size_t>(1, std::size_t(std::ceil(options.min_share * t)));
  const DepthMeshOptions& m = options.mesh;
  AverageImages out;
  out.depth.assign(n, 0.0f);
  out.variance.assign(n, 0.0f);
  out.amplitude.assign(n, 0.0f);

  // Rows are independent; each writes only its own pixels, so the result is thread-count free.
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 4), [&](const tbb::blocked_range<int>& rows) {
    std::vector<float> z(t), a(t), dev(t);
    for (int v = rows.begin(); v != rows.end(); ++v)
      for (int u = 0; u < w; ++u) {
        const std::size_t i = std::size_t(v) * w + u;
        std::size_t k = 0;
        for (std::size_t f = 0; f < t; ++f) {
          const float zf = view.frames[f].depth_m[i], af = view.frames[f].amplitude[i];
          if (zf >= m.min_depth && zf <= m.max_depth && af >= m.min_amplitude &&
              std::isfinite(zf)) {
            z[k] = zf;
            a[k] = af;
            ++k;
          }
        }
        if (k < min_count) continue;
        std::copy_n(z.begin(), k, dev.begin());
        std::nth_element(dev.begin(), dev.begin() + k / 2, dev.begin() + k);
        const float median = dev[k / 2];
        for (std::size_t s = 0; s < k; ++s) dev[s] = std::abs(z[s] - median);
        std::nth_element(dev.begin(), dev.begin() + k / 2, dev.begin() + k);
        const float sigma = std::max(options.min_sigma, 1.4826f * dev[k / 2]);
        const float limit = options.outlier_sigmas * sigma;
        // Sums relative to the median keep float cancellation away from the variance.
        double sum = 0, sum2 = 0, sum_a = 0;
        std::size_t inliers = 0;
        for (std::size_t s = 0; s < k; ++s) {
          const double d = double(z[s]) - median;
          if (std::abs(d) > limit) continue;
          sum += d;
          sum2 += d * d;
          sum_a += a[s];
          ++inliers;
        }
        if (inliers < min_count) continue;
        const double mean = sum / double(inliers);
        const double var =
            inliers > 1 ? std::max(0.0, (sum2 - sum * mean) / double(inliers - 1)) : 0.0;
        if (std::sqrt(var) > options.max_sigma) continue;
        out.depth[i] = float(median + mean);
        out.variance[i] = float(var);
        out.amplitude[i] = float(sum_a / double(inliers));
      }
  });
  return out;
}

ViewMesh average_view_mesh(const TofView& view, const TemporalAverageOptions& options) {
  const AverageImages images = average_view_images(view, options);
  ViewMesh mesh = triangulate_depth(view.intrinsics, images.depth, images.amplitude,
                                    images.variance, options.mesh);
  if (mesh.points.empty())
    throw std::invalid_argument("temporal average: " + view_label(view) + " has no foreground (" +
                                std::to_string(view.frames.size()) +
                                " frames; no pixel passed the depth, amplitude and stability "
                                "thresholds in enough of them to form a face)");
  return mesh;
}

}  // namespace ss::scan
