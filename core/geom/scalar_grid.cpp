#include "core/geom/scalar_grid.hpp"

#include "core/memory/huge_pages.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ss::geom {

void ScalarGrid::allocate(const Eigen::Vector3f& grid_origin, float grid_spacing, int size_x,
                          int size_y, int size_z) {
  if (size_x < 2 || size_y < 2 || size_z < 2)
    throw std::invalid_argument("ScalarGrid: at least 2 nodes per axis are needed");
  if (!(grid_spacing > 0) || !std::isfinite(grid_spacing) || !grid_origin.allFinite())
    throw std::invalid_argument("ScalarGrid: spacing must be finite and positive");
  origin = grid_origin;
  spacing = grid_spacing;
  nx = size_x;
  ny = size_y;
  nz = size_z;
  values.reset(new float[node_count()]);
  advise_huge_pages(values.get(), sizeof(float) * node_count());
}

bool ScalarGrid::contains(const Eigen::Vector3f& p) const {
  const Eigen::Vector3f hi = box_max();
  return (p.array() >= origin.array()).all() && (p.array() <= hi.array()).all();
}

Eigen::Vector3f ScalarGrid::clamp(const Eigen::Vector3f& p) const {
  return p.cwiseMax(origin).cwiseMin(box_max());
}

namespace {

// Cell index and fraction along one axis, clamped to the grid; `inside` is false when clamped.
inline void locate(float u, int n, int* cell, float* frac, bool* inside) {
  *inside = u >= 0.0f && u <= static_cast<float>(n - 1);
  if (!(u > 0.0f)) {  // also catches NaN
    *cell = 0;
    *frac = 0.0f;
    return;
  }
  if (u >= static_cast<float>(n - 1)) {
    *cell = n - 2;
    *frac = 1.0f;
    return;
  }
  const int c = std::min(static_cast<int>(u), n - 2);
  *cell = c;
  *frac = u - static_cast<float>(c);
}

}  // namespace

float ScalarGrid::sample(const Eigen::Vector3f& p) const {
  const float inv = 1.0f / spacing;
  int ci, cj, ck;
  float fx, fy, fz;
  bool in;
  locate((p.x() - origin.x()) * inv, nx, &ci, &fx, &in);
  locate((p.y() - origin.y()) * inv, ny, &cj, &fy, &in);
  locate((p.z() - origin.z()) * inv, nz, &ck, &fz, &in);
  const std::size_t sx = 1, sy = static_cast<std::size_t>(nx), sz = sy * ny;
  const float* v = values.get() + index(ci, cj, ck);
  const float c00 = v[0] + fx * (v[sx] - v[0]);
  const float c10 = v[sy] + fx * (v[sy + sx] - v[sy]);
  const float c01 = v[sz] + fx * (v[sz + sx] - v[sz]);
  const float c11 = v[sz + sy] + fx * (v[sz + sy + sx] - v[sz + sy]);
  const float c0 = c00 + fy * (c10 - c00);
  const float c1 = c01 + fy * (c11 - c01);
  return c0 + fz * (c1 - c0);
}

float ScalarGrid::sample(const Eigen::Vector3f& p, Eigen::Vector3f* gradient) const {
  const float inv = 1.0f / spacing;
  int ci, cj, ck;
  float fx, fy, fz;
  bool inx, iny, inz;
  locate((p.x() - origin.x()) * inv, nx, &ci, &fx, &inx);
  locate((p.y() - origin.y()) * inv, ny, &cj, &fy, &iny);
  locate((p.z() - origin.z()) * inv, nz, &ck, &fz, &inz);
  const std::size_t sx = 1, sy = static_cast<std::size_t>(nx), sz = sy * ny;
  const float* v = values.get() + index(ci, cj, ck);
  const float v000 = v[0], v100 = v[sx], v010 = v[sy], v110 = v[sy + sx];
  const float v001 = v[sz], v101 = v[sz + sx], v011 = v[sz + sy], v111 = v[sz + sy + sx];
  const float c00 = v000 + fx * (v100 - v000);
  const float c10 = v010 + fx * (v110 - v010);
  const float c01 = v001 + fx * (v101 - v001);
  const float c11 = v011 + fx * (v111 - v011);
  const float c0 = c00 + fy * (c10 - c00);
  const float c1 = c01 + fy * (c11 - c01);
  if (gradient) {
    const float dx0 = (v100 - v000) + fy * ((v110 - v010) - (v100 - v000));
    const float dx1 = (v101 - v001) + fy * ((v111 - v011) - (v101 - v001));
    const float gx = dx0 + fz * (dx1 - dx0);
    const float gy = (c10 - c00) + fz * ((c11 - c01) - (c10 - c00));
    const float gz = c1 - c0;
    *gradient =
        Eigen::Vector3f(inx ? gx * inv : 0.0f, iny ? gy * inv : 0.0f, inz ? gz * inv : 0.0f);
  }
  return c0 + fz * (c1 - c0);
}

}  // namespace ss::geom
