#include "core/geom/distance_transform.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>

namespace ss::geom {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Scratch space of the 1D transform for lines of up to n samples.
struct Envelope {
  std::vector<float> f, d, z;
  std::vector<int> v;
  explicit Envelope(int n) : f(n), d(n), z(n + 1), v(n) {}
};

// d[q] = min over p of (q - p)^2 + f[p], skipping infinite f (so envelopes never hold them).
void transform_line(Envelope& e, int n) {
  const float* f = e.f.data();
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (!(f[q] < kInf)) continue;
    const float fq = f[q] + static_cast<float>(q) * static_cast<float>(q);
    while (k >= 0) {
      const int p = e.v[k];
      const float s =
          (fq - (f[p] + static_cast<float>(p) * static_cast<float>(p))) / (2.0f * (q - p));
      if (s > e.z[k]) {
        ++k;
        e.v[k] = q;
        e.z[k] = s;
        break;
      }
      --k;
    }
    if (k < 0) {
      k = 0;
      e.v[0] = q;
      e.z[0] = -kInf;
    }
  }
  if (k < 0) {
    for (int q = 0; q < n; ++q) e.d[q] = kInf;
    return;
  }
  e.z[k + 1] = kInf;
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (e.z[j + 1] < static_cast<float>(q)) ++j;
    const float dq = static_cast<float>(q - e.v[j]);
    e.d[q] = dq * dq + f[e.v[j]];
  }
}

// Runs the 1D transform along one axis of the grid for every line of that axis.
void transform_axis(std::vector<float>& g, int nx, int ny, int nz, int axis) {
  const int n[3] = {nx, ny, nz};
  const std::size_t stride[3] = {1, static_cast<std::size_t>(nx),
                                 static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)};
  const int a = (axis + 1) % 3, b = (axis + 2) % 3;
  const int len = n[axis];
  const std::size_t lines = static_cast<std::size_t>(n[a]) * static_cast<std::size_t>(n[b]);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, lines, 64), [&](const auto& r) {
    Envelope e(len);
    for (std::size_t line = r.begin(); line < r.end(); ++line) {
      const std::size_t ia = line % static_cast<std::size_t>(n[a]);
      const std::size_t ib = line / static_cast<std::size_t>(n[a]);
      const std::size_t base = ia * stride[a] + ib * stride[b];
      bool any = false;
      for (int q = 0; q < len; ++q) {
        e.f[q] = g[base + q * stride[axis]];
        any = any || e.f[q] < kInf;
      }
      if (!any) continue;  // stays infinite
      transform_line(e, len);
      for (int q = 0; q < len; ++q) g[base + q * stride[axis]] = e.d[q];
    }
  });
}

}  // namespace

std::vector<float> squared_distance_transform(const std::vector<std::uint8_t>& feature, int nx,
                                              int ny, int nz) {
  if (nx <= 0 || ny <= 0 || nz <= 0)
    throw std::invalid_argument("squared_distance_transform: grid sizes must be positive");
  const std::size_t nodes =
      static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) * static_cast<std::size_t>(nz);
  if (feature.size() != nodes)
    throw std::invalid_argument("squared_distance_transform: " + std::to_string(feature.size()) +
                                " feature flags for " + std::to_string(nodes) + " nodes");
  std::vector<float> g(nodes);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nodes, 1 << 16), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) g[i] = feature[i] ? 0.0f : kInf;
  });
  for (int axis = 0; axis < 3; ++axis) transform_axis(g, nx, ny, nz, axis);
  return g;
}

}  // namespace ss::geom
