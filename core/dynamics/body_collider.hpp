#pragma once
// What hair collides with: a signed distance field of the head and bust on a regular grid, in
// head coordinates (it moves rigidly with the pose track), built from a closed triangle mesh or
// from the analytic demo bust. Metres, negative inside.
#include "core/geom/scalar_grid.hpp"
#include "core/scene/mesh.hpp"
#include "core/scene/strand_set.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace ss::dynamics {

struct BodyCollider {
  // Signed distance to the body surface (metres, negative inside), head coordinates. Only the
  // part of the body the hair can reach is sampled; beyond the grid's box nothing collides.
  geom::ScalarGrid distance;
  // Per block of 2 x 2 x 2 cells of `distance`, the smallest of its 27 node values: a lower
  // bound of the trilinear field anywhere in the block, so most points far from the body are
  // told apart with one read of a small table. Filled by build_bounds(); empty means unknown.
  std::vector<float> bounds;
  int bounds_nx = 0, bounds_ny = 0, bounds_nz = 0;
  // `bounds` inside a border of blocks that never touch, (bounds_nx + 2) x (bounds_ny + 2) x
  // (bounds_nz + 2), in steps of kBoundStep rounded down and capped at 255 (so still lower
  // bounds), one byte a block and 3 bytes of padding at the end: the SIMD lookups clamp the
  // block index into the border instead of testing the grid's box, and a quarter of the float
  // table stays in cache.
  static constexpr float kBoundStep = 0.00025f;  // metres
  std::vector<std::uint8_t> padded_bounds_q;

  bool empty() const { return distance.empty(); }
  // Fills `bounds` from `distance` (the builders below call it; call it again after changing
  // the field by hand).
  void build_bounds();
  // Trilinear signed distance at p (head coordinates); +infinity outside the grid's box or for an
  // empty collider.
  float signed_distance(const Eigen::Vector3f& p) const;
  // The same, and the gradient of the trilinear interpolant (unnormalised).
  float signed_distance(const Eigen::Vector3f& p, Eigen::Vector3f* gradient) const;
};

struct ColliderOptions {
  float cell = 0.004f;                 // grid spacing, metres
  float padding = 0.01f;               // the grid reaches this far beyond the region asked for
  std::size_t max_nodes = 20'000'000;  // refuse larger grids
};

// Box every point of `strands` can reach while its root stays put and its length is kept: the
// roots' box grown by the longest strand's arc length. Throws std::invalid_argument for an
// invalid or empty set.
void strand_reach_box(const StrandSetData& strands, Eigen::Vector3f* lo, Eigen::Vector3f* hi);

// Signed distance field of a closed mesh over the part of the box [lo, hi] the mesh occupies
// (plus padding): inside by crossing parity along grid lines in x, y and z (majority vote), the
// distance from Euclidean distance transforms of the inside and outside nodes, replaced by the
// exact closest-triangle distance within four cells of the surface. An empty collider when the
// box misses the mesh. Deterministic for any thread count. Throws std::invalid_argument for an
// empty or open mesh (one with boundary edges has no inside), non-finite vertices, a bad box or
// options, or a grid above max_nodes.
BodyCollider collider_from_mesh(const MeshData& mesh, const Eigen::Vector3f& lo,
                                const Eigen::Vector3f& hi, const ColliderOptions& options = {});

// The same from the analytic implicit surface of the demo bust, sampled at the nodes (exact near
// the surface, where collisions read it). Throws std::invalid_argument as above.
BodyCollider collider_from_shape(const synthetic::HeadShape& shape, const Eigen::Vector3f& lo,
                                 const Eigen::Vector3f& hi, const ColliderOptions& options = {});

// ---- inline sampling used by the simulators' inner loops ----

// False when (x, y, z) is certainly at least `margin` from the body: outside the grid's box, or
// in a block whose lower bound is at least margin. True otherwise (also without bounds).
inline bool may_touch(const BodyCollider& c, float x, float y, float z, float margin) {
  const geom::ScalarGrid& g = c.distance;
  const float inv = 0.5f / g.spacing;
  const float u = (x - g.origin.x()) * inv, v = (y - g.origin.y()) * inv,
              w = (z - g.origin.z()) * inv;
  const float mx = 0.5f * static_cast<float>(g.nx - 1), my = 0.5f * static_cast<float>(g.ny - 1),
              mz = 0.5f * static_cast<float>(g.nz - 1);
  if (!(u >= 0.0f && u <= mx && v >= 0.0f && v <= my && w >= 0.0f && w <= mz)) return false;
  if (c.bounds.empty()) return true;
  const int i = std::min(static_cast<int>(u), c.bounds_nx - 1);
  const int j = std::min(static_cast<int>(v), c.bounds_ny - 1);
  const int k = std::min(static_cast<int>(w), c.bounds_nz - 1);
  return c.bounds[static_cast<std::size_t>(i) +
                  static_cast<std::size_t>(c.bounds_nx) *
                      (static_cast<std::size_t>(j) + static_cast<std::size_t>(c.bounds_ny) * k)] <
         margin;
}

// Trilinear value and gradient at (x, y, z) of `grid`; false (and nothing written) outside the
// grid's box.
inline bool sample_distance(const geom::ScalarGrid& grid, float x, float y, float z, float* d,
                            float* gx, float* gy, float* gz) {
  const float inv = 1.0f / grid.spacing;
  const float u = (x - grid.origin.x()) * inv;
  const float v = (y - grid.origin.y()) * inv;
  const float w = (z - grid.origin.z()) * inv;
  const float mx = static_cast<float>(grid.nx - 1), my = static_cast<float>(grid.ny - 1),
              mz = static_cast<float>(grid.nz - 1);
  if (!(u >= 0.0f && u <= mx && v >= 0.0f && v <= my && w >= 0.0f && w <= mz)) return false;
  const int i = std::min(static_cast<int>(u), grid.nx - 2);
  const int j = std::min(static_cast<int>(v), grid.ny - 2);
  const int k = std::min(static_cast<int>(w), grid.nz - 2);
  const float fx = u - static_cast<float>(i), fy = v - static_cast<float>(j),
              fz = w - static_cast<float>(k);
  const std::size_t sy = static_cast<std::size_t>(grid.nx);
  const std::size_t sz = sy * static_cast<std::size_t>(grid.ny);
  const float* p = grid.values.get() + grid.index(i, j, k);
  const float v000 = p[0], v100 = p[1], v010 = p[sy], v110 = p[sy + 1];
  const float v001 = p[sz], v101 = p[sz + 1], v011 = p[sz + sy], v111 = p[sz + sy + 1];
  const float c00 = v000 + fx * (v100 - v000), c10 = v010 + fx * (v110 - v010);
  const float c01 = v001 + fx * (v101 - v001), c11 = v011 + fx * (v111 - v011);
  const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
  *d = c0 + fz * (c1 - c0);
  // d/dx of the trilinear interpolant
  const float dx00 = v100 - v000, dx10 = v110 - v010, dx01 = v101 - v001, dx11 = v111 - v011;
  const float dx0 = dx00 + fy * (dx10 - dx00), dx1 = dx01 + fy * (dx11 - dx01);
  *gx = (dx0 + fz * (dx1 - dx0)) * inv;
  *gy = ((c10 - c00) + fz * ((c11 - c01) - (c10 - c00))) * inv;
  *gz = (c1 - c0) * inv;
  return true;
}

}  // namespace ss::dynamics
