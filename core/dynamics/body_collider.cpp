#include "core/dynamics/body_collider.hpp"

#include "core/geom/distance_transform.hpp"
#include "core/geom/surface_query.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace ss::dynamics {

namespace {

using Vec3 = Eigen::Vector3f;

void check_options(const ColliderOptions& o) {
  if (!(o.cell > 0) || !std::isfinite(o.cell))
    throw std::invalid_argument("collider: cell must be finite and positive");
  if (!(o.padding >= 0) || !std::isfinite(o.padding))
    throw std::invalid_argument("collider: padding must be finite and >= 0");
}

void check_box(const Vec3& lo, const Vec3& hi) {
  if (!lo.allFinite() || !hi.allFinite() || (hi.array() < lo.array()).any())
    throw std::invalid_argument("collider: the box must be finite with lo <= hi");
}

// Grid over (region box ∩ body box) grown by the padding; false when they do not meet.
bool make_grid(const Vec3& lo, const Vec3& hi, const Vec3& body_lo, const Vec3& body_hi,
               const ColliderOptions& o, geom::ScalarGrid* grid) {
  const Vec3 a = lo.cwiseMax(body_lo) - Vec3::Constant(o.padding);
  const Vec3 b = hi.cwiseMin(body_hi) + Vec3::Constant(o.padding);
  if ((b.array() < a.array()).any()) return false;
  int n[3];
  double nodes = 1;
  for (int d = 0; d < 3; ++d) {
    n[d] = std::max(2, static_cast<int>(std::ceil((b[d] - a[d]) / o.cell)) + 1);
    nodes *= n[d];
    if (nodes > static_cast<double>(o.max_nodes))
      throw std::invalid_argument("collider: a " + std::to_string(o.cell * 1e3f) +
                                  " mm grid over the reachable body needs more than " +
                                  std::to_string(o.max_nodes) + " nodes");
  }
  grid->allocate(a, o.cell, n[0], n[1], n[2]);
  return true;
}

}  // namespace

void BodyCollider::build_bounds() {
  bounds.clear();
  padded_bounds_q.clear();
  bounds_nx = bounds_ny = bounds_nz = 0;
  if (empty()) return;
  const geom::ScalarGrid& g = distance;
  bounds_nx = std::max(1, (g.nx - 1 + 1) / 2);
  bounds_ny = std::max(1, (g.ny - 1 + 1) / 2);
  bounds_nz = std::max(1, (g.nz - 1 + 1) / 2);
  bounds.assign(static_cast<std::size_t>(bounds_nx) * bounds_ny * bounds_nz,
                std::numeric_limits<float>::infinity());
  tbb::parallel_for(tbb::blocked_range<int>(0, bounds_nz), [&](const tbb::blocked_range<int>& r) {
    for (int k = r.begin(); k < r.end(); ++k)
      for (int j = 0; j < bounds_ny; ++j)
        for (int i = 0; i < bounds_nx; ++i) {
          float lo = std::numeric_limits<float>::infinity();
          for (int c = 2 * k; c <= std::min(2 * k + 2, g.nz - 1); ++c)
            for (int b = 2 * j; b <= std::min(2 * j + 2, g.ny - 1); ++b)
              for (int a = 2 * i; a <= std::min(2 * i + 2, g.nx - 1); ++a)
                lo = std::min(lo, g.values[g.index(a, b, c)]);
          bounds[static_cast<std::size_t>(i) +
                 static_cast<std::size_t>(bounds_nx) *
                     (static_cast<std::size_t>(j) + static_cast<std::size_t>(bounds_ny) * k)] = lo;
        }
  });
  const std::size_t px = static_cast<std::size_t>(bounds_nx) + 2;
  const std::size_t py = static_cast<std::size_t>(bounds_ny) + 2;
  const std::size_t pz = static_cast<std::size_t>(bounds_nz) + 2;
  padded_bounds_q.assign(px * py * pz + 3, 255);
  for (int k = 0; k < bounds_nz; ++k)
    for (int j = 0; j < bounds_ny; ++j)
      for (int i = 0; i < bounds_nx; ++i) {
        const float steps = std::floor(
            bounds[static_cast<std::size_t>(i) +
                   static_cast<std::size_t>(bounds_nx) *
                       (static_cast<std::size_t>(j) + static_cast<std::size_t>(bounds_ny) * k)] /
            kBoundStep);
        padded_bounds_q[static_cast<std::size_t>(i) + 1 +
                        px * (static_cast<std::size_t>(j) + 1 +
                              py * (static_cast<std::size_t>(k) + 1))] =
            steps >= 255.0f ? 255
            : steps > 0.0f  ? static_cast<std::uint8_t>(steps)
                            : 0;
      }
}

float BodyCollider::signed_distance(const Eigen::Vector3f& p) const {
  Vec3 g;
  return signed_distance(p, &g);
}

float BodyCollider::signed_distance(const Eigen::Vector3f& p, Eigen::Vector3f* gradient) const {
  float d = 0, gx = 0, gy = 0, gz = 0;
  if (empty() || !sample_distance(distance, p.x(), p.y(), p.z(), &d, &gx, &gy, &gz)) {
    *gradient = Vec3::Zero();
    return std::numeric_limits<float>::infinity();
  }
  *gradient = Vec3(gx, gy, gz);
  return d;
}

void strand_reach_box(const StrandSetData& strands, Eigen::Vector3f* lo, Eigen::Vector3f* hi) {
  const std::string problem = strands.validate();
  if (!problem.empty()) throw std::invalid_argument("strand_reach_box: " + problem);
  if (strands.point_count() == 0) throw std::invalid_argument("strand_reach_box: no points");
  Vec3 a = Vec3::Constant(std::numeric_limits<float>::max()), b = -a;
  float longest = 0;
  for (std::size_t s = 0; s < strands.strand_count(); ++s) {
    const std::uint32_t begin = strands.offsets[s], end = strands.offsets[s + 1];
    if (begin == end) continue;
    const Vec3 r = strands.positions.row(begin).transpose();
    a = a.cwiseMin(r);
    b = b.cwiseMax(r);
    float length = 0;
    for (std::uint32_t i = begin + 1; i < end; ++i)
      length += (strands.positions.row(i) - strands.positions.row(i - 1)).norm();
    longest = std::max(longest, length);
  }
  *lo = a - Vec3::Constant(longest);
  *hi = b + Vec3::Constant(longest);
}

BodyCollider collider_from_mesh(const MeshData& mesh, const Eigen::Vector3f& lo,
                                const Eigen::Vector3f& hi, const ColliderOptions& options) {
  check_options(options);
  check_box(lo, hi);
  if (mesh.mesh.n_faces() == 0) throw std::invalid_argument("collider: the mesh has no faces");
  Vec3 body_lo = Vec3::Constant(std::numeric_limits<float>::max()), body_hi = -body_lo;
  for (const auto vh : mesh.mesh.vertices()) {
    const auto& q = mesh.mesh.point(vh);
    const Vec3 p(q[0], q[1], q[2]);
    if (!p.allFinite())
      throw std::invalid_argument("collider: mesh vertex " + std::to_string(vh.idx()) +
                                  " is not finite");
    body_lo = body_lo.cwiseMin(p);
    body_hi = body_hi.cwiseMax(p);
  }
  // The mesh is borrowed for the duration of the build.
  const geom::SurfaceQuery query({geom::SurfaceMesh{
      std::shared_ptr<const MeshData>(std::shared_ptr<const MeshData>(), &mesh)}});
  if (!query.is_closed(0))
    throw std::invalid_argument(
        "collider: the mesh is not closed (it has boundary edges), so it has no inside");

  BodyCollider c;
  geom::ScalarGrid& g = c.distance;
  if (!make_grid(lo, hi, body_lo, body_hi, options, &g)) return c;
  const int n[3] = {g.nx, g.ny, g.nz};
  const std::size_t N = g.node_count();
  const float h = g.spacing;

  // Inside by crossing parity along the grid lines of each axis; two votes of three decide.
  std::vector<std::uint8_t> votes(N, 0);
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const std::size_t lines = static_cast<std::size_t>(n[a]) * static_cast<std::size_t>(n[b]);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, lines, 16), [&](const auto& r) {
      for (std::size_t line = r.begin(); line < r.end(); ++line) {
        int ijk[3];
        ijk[a] = static_cast<int>(line % static_cast<std::size_t>(n[a]));
        ijk[b] = static_cast<int>(line / static_cast<std::size_t>(n[a]));
        ijk[axis] = 0;
        const Vec3 start = g.position(ijk[0], ijk[1], ijk[2]);
        if (start[a] < body_lo[a] || start[a] > body_hi[a] || start[b] < body_lo[b] ||
            start[b] > body_hi[b])
          continue;
        Vec3 dir = Vec3::Zero();
        dir[axis] = 1.0f;
        // The ray starts outside the body's box (the grid may begin inside the body), so the
        // parity counts every crossing before a node.
        const float lead = std::max(0.0f, start[axis] - body_lo[axis]) + h;
        const Vec3 from = start - (lead + h) * dir;
        const auto hits =
            query.crossings(from, dir, lead + h + h * static_cast<float>(n[axis] + 1), 0);
        std::size_t next = 0;
        int parity = 0;
        for (int q = 0; q < n[axis]; ++q) {
          const float t = lead + h + h * static_cast<float>(q);
          while (next < hits.size() && hits[next].distance < t) {
            parity ^= 1;
            ++next;
          }
          ijk[axis] = q;
          votes[g.index(ijk[0], ijk[1], ijk[2])] += static_cast<std::uint8_t>(parity);
        }
      }
    });
  }
  std::vector<std::uint8_t> inside(N), outside(N);
  for (std::size_t i = 0; i < N; ++i) {
    inside[i] = votes[i] >= 2;
    outside[i] = !inside[i];
  }
  const std::vector<float> to_in = geom::squared_distance_transform(inside, n[0], n[1], n[2]);
  const std::vector<float> to_out = geom::squared_distance_transform(outside, n[0], n[1], n[2]);
  const float band = 4.0f * h;
  const float far = 1.0f;  // no surface in the grid at all
  float* values = g.values.get();
  tbb::parallel_for(tbb::blocked_range<int>(0, n[2]), [&](const tbb::blocked_range<int>& r) {
    for (int k = r.begin(); k < r.end(); ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = 0; i < n[0]; ++i) {
          const std::size_t id = g.index(i, j, k);
          const bool in = inside[id] != 0;
          const float e = in ? to_out[id] : to_in[id];
          float d = std::isfinite(e) ? (std::sqrt(e) - 0.5f) * h : far;
          d = std::max(d, 0.0f);
          if (d < band) {
            const geom::SurfaceHit hit = query.closest_point(g.position(i, j, k), band + h);
            if (hit.valid()) d = hit.distance;
          }
          values[id] = in ? -d : d;
        }
  });
  c.build_bounds();
  return c;
}

BodyCollider collider_from_shape(const synthetic::HeadShape& shape, const Eigen::Vector3f& lo,
                                 const Eigen::Vector3f& hi, const ColliderOptions& options) {
  check_options(options);
  check_box(lo, hi);
  BodyCollider c;
  geom::ScalarGrid& g = c.distance;
  if (!make_grid(lo, hi, shape.box_min(), shape.box_max(), options, &g)) return c;
  float* values = g.values.get();
  tbb::parallel_for(tbb::blocked_range<int>(0, g.nz), [&](const tbb::blocked_range<int>& r) {
    for (int k = r.begin(); k < r.end(); ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i)
          values[g.index(i, j, k)] = shape.distance(g.position(i, j, k));
  });
  c.build_bounds();
  return c;
}

}  // namespace ss::dynamics
