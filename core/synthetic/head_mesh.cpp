#include "core/synthetic/head_mesh.hpp"

#include "core/geom/iso_surface.hpp"
#include "core/synthetic/random.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace ss::synthetic {

namespace {

using Vec3 = Eigen::Vector3f;

// Polynomial smooth minimum (blend radius k, metres); keeps the 1-Lipschitz property of its inputs.
inline float smin(float a, float b, float k) {
  const float h = std::max(k - std::abs(a - b), 0.0f) / k;
  return std::min(a, b) - h * h * k * 0.25f;
}
inline float smax(float a, float b, float k) {
  return -smin(-a, -b, k);
}

// Canonical proportions the parameters scale from.
constexpr float kCanonicalHeight = 0.23f;
constexpr float kCanonicalWidth = 0.16f;
constexpr float kCanonicalDepth = 0.20f;
constexpr float kCanonicalShoulders = 0.40f;
// Margin added to bounding-sphere tests so a skipped primitive could not have touched the blend.
constexpr float kSkipMargin = 0.005f;

}  // namespace

HeadShape::Ellipsoid HeadShape::ellipsoid(const Vec3& c, const Vec3& r) {
  Ellipsoid e;
  e.c = c;
  e.r = r;
  e.inv_r = r.cwiseInverse();
  e.inv_r2 = e.inv_r.cwiseProduct(e.inv_r);
  e.bound = r.maxCoeff();
  return e;
}

namespace {

// Distance estimate to an ellipsoid (the k0 (k0 - 1) / k1 bound): exact on the surface, close
// nearby, never far off for the mild eccentricities used here.
template <class E>
inline float ellipsoid_distance(const E& e, const Vec3& p) {
  const Vec3 d = p - e.c;
  const float k0 = d.cwiseProduct(e.inv_r).norm();
  const float k1 = d.cwiseProduct(e.inv_r2).norm();
  if (k1 < 1e-12f) return -e.r.minCoeff();
  return k0 * (k0 - 1.0f) / k1;
}

template <class C>
inline float capsule_distance(const C& c, const Vec3& p) {
  const Vec3 pa = p - c.a, ba = c.b - c.a;
  const float h = std::clamp(pa.dot(ba) / ba.dot(ba), 0.0f, 1.0f);
  return (pa - ba * h).norm() - (c.ra + (c.rb - c.ra) * h);
}

// True when the sphere (c, r) is at least `gap` away from p: then nothing inside it can reach a
// blend of radius below gap. Squared distances keep the test free of square roots.
inline bool beyond(const Vec3& c, float r, const Vec3& p, float gap) {
  const float reach = r + gap;
  return gap > -r && (p - c).squaredNorm() >= reach * reach;
}

// Adds (smoothly) an ellipsoid to a running union, skipping it when it cannot change the result.
template <class E>
inline float add(float f, const E& e, const Vec3& p, float k) {
  if (beyond(e.c, e.bound, p, f + k + kSkipMargin)) return f;
  return smin(f, ellipsoid_distance(e, p), k);
}

template <class E>
inline float carve(float f, const E& e, const Vec3& p, float k) {
  if (beyond(e.c, e.bound, p, k - f + kSkipMargin)) return f;
  return smax(f, -ellipsoid_distance(e, p), k);
}

}  // namespace

HeadShape::HeadShape(const HeadParams& params) {
  // Sizes within a factor of two of an adult head keep the primitives from passing each other.
  const auto near_canonical = [](float v, float canonical) {
    return std::isfinite(v) && v >= 0.5f * canonical && v <= 2.0f * canonical;
  };
  if (!near_canonical(params.head_height, kCanonicalHeight) ||
      !near_canonical(params.head_width, kCanonicalWidth) ||
      !near_canonical(params.head_depth, kCanonicalDepth) ||
      !near_canonical(params.shoulder_width, kCanonicalShoulders))
    throw std::invalid_argument(
        "HeadParams: head height/width/depth and shoulder width must lie within a factor of 2 of "
        "0.23/0.16/0.20/0.40 m");
  // Between a short bust (shoulders just clear of the chin) and the bottom of the chest.
  if (!std::isfinite(params.bust_bottom) || params.bust_bottom > -1.4f * params.head_height ||
      params.bust_bottom < -2.6f * params.head_height)
    throw std::invalid_argument("HeadParams: bust_bottom " + std::to_string(params.bust_bottom) +
                                " m outside [-2.6, -1.4] head heights");
  if (!std::isfinite(params.variation) || params.variation < 0 || params.variation > 0.2f)
    throw std::invalid_argument("HeadParams: variation must be in [0, 0.2]");

  Rng rng(params.seed, 0);
  const float v = params.variation;
  const auto jitter = [&]() { return 1.0f + v * rng.symmetric(); };
  // One statement per draw: argument evaluation order is unspecified.
  const float jx = jitter(), jy = jitter(), jz = jitter();
  const Vec3 s(params.head_width / kCanonicalWidth * jx, params.head_height / kCanonicalHeight * jy,
               params.head_depth / kCanonicalDepth * jz);
  const float sm = (s.x() + s.y() + s.z()) / 3.0f;
  const auto hp = [&](float x, float y, float z) { return Vec3(x * s.x(), y * s.y(), z * s.z()); };
  const auto hr = [&](float x, float y, float z, float j) {
    return Vec3(x * s.x() * j, y * s.y() * j, z * s.z() * j);
  };

  cranium_ = ellipsoid(hp(0, 0.003f, -0.008f), hr(0.078f, 0.102f, 0.099f, 1.0f));
  face_ = ellipsoid(hp(0, -0.045f, 0.020f), hr(0.062f, 0.075f, 0.070f, 1.0f));
  const float jaw_j = jitter();
  jaw_ = ellipsoid(hp(0, -0.075f, 0.0f), hr(0.058f * jaw_j, 0.045f, 0.060f, 1.0f));
  chin_ = ellipsoid(hp(0, -0.103f, 0.063f), hr(0.024f, 0.020f, 0.020f, jitter()));
  brow_ = ellipsoid(hp(0, 0.030f, 0.072f), hr(0.058f, 0.016f, 0.022f, 1.0f));
  const float cheek_j = jitter();
  const float eye_j = jitter();
  for (int side = 0; side < 2; ++side) {
    const float sx = side == 0 ? -1.0f : 1.0f;
    cheek_[side] = ellipsoid(hp(sx * 0.043f, -0.020f, 0.052f), hr(0.021f, 0.015f, 0.020f, cheek_j));
    socket_[side] = ellipsoid(hp(sx * 0.031f, 0.012f, 0.094f), hr(0.017f, 0.013f, 0.015f, eye_j));
    eye_[side] = ellipsoid(hp(sx * 0.031f, 0.012f, 0.075f), hr(0.0115f, 0.0115f, 0.0115f, eye_j));
    ear_[side] = ellipsoid(hp(sx * 0.077f, -0.008f, -0.012f), hr(0.011f, 0.030f, 0.018f, jitter()));
  }
  const float nose_j = jitter();
  nose_.a = hp(0, 0.012f, 0.086f);
  nose_.b = hp(0, -0.030f, 0.086f + 0.022f * nose_j);
  nose_.ra = 0.006f * sm;
  nose_.rb = 0.010f * sm * nose_j;
  nose_bound_ = (nose_.b - nose_.a).norm() + std::max(nose_.ra, nose_.rb);
  nostrils_ = ellipsoid(hp(0, -0.034f, 0.097f), hr(0.017f, 0.009f, 0.011f, nose_j));
  lips_ = ellipsoid(hp(0, -0.068f, 0.082f), hr(0.024f, 0.009f, 0.011f, 1.0f));
  head_centre_ = hp(0, -0.01f, 0.0f);
  {
    const Ellipsoid* parts[] = {&chin_, &brow_,      &cheek_[0],  &cheek_[1], &nostrils_,
                                &lips_, &socket_[0], &socket_[1], &eye_[0],   &eye_[1]};
    Vec3 c = Vec3::Zero();
    for (const Ellipsoid* e : parts) c += e->c;
    c = (c + nose_.a + nose_.b) / static_cast<float>(std::size(parts) + 2);
    float r = std::max((nose_.a - c).norm() + nose_.ra, (nose_.b - c).norm() + nose_.rb);
    for (const Ellipsoid* e : parts) r = std::max(r, (e->c - c).norm() + e->bound);
    features_centre_ = c;
    features_bound_ = r;
  }
  head_bound_ = 0.16f * std::max({s.x(), s.y(), s.z()});

  // The body keeps its absolute size (shoulders, bust bottom); only its attachment follows the
  // head.
  const float bx = params.shoulder_width / kCanonicalShoulders;
  const float neck_top = -0.06f * s.y();
  const float bottom = params.bust_bottom;
  // The shoulder line follows the head height but stays clear of the bottom cut.
  const float shoulder_y = std::max(bottom + 0.12f, -0.28f * s.y());
  neck_.a = Vec3(0, neck_top, -0.020f * s.z());
  neck_.b = Vec3(0, shoulder_y + 0.01f, -0.015f);
  neck_.ra = 0.052f * sm;
  neck_.rb = 0.060f * sm;
  for (int side = 0; side < 2; ++side) {
    const float sx = side == 0 ? -1.0f : 1.0f;
    shoulder_[side].a = Vec3(0, shoulder_y + 0.03f, -0.015f);
    shoulder_[side].b = Vec3(sx * 0.145f * bx, shoulder_y - 0.015f, -0.010f);
    shoulder_[side].ra = 0.060f * bx;
    shoulder_[side].rb = 0.055f * bx;  // so the shoulder tip sits at shoulder_width / 2
  }
  body_top_ = neck_.a.y() + std::max(neck_.ra, neck_.rb);
  chest_ = ellipsoid(Vec3(0, shoulder_y - 0.12f, -0.005f), Vec3(0.175f * bx, 0.15f, 0.105f));
  bottom_ = bottom;

  // Hairline height over the azimuth around the cranium: forehead, above the ears, nape.
  hairline_front_ = 0.056f * s.y();
  hairline_side_ = 0.012f * s.y();
  hairline_back_ = -0.085f * s.y();

  // Box of every primitive, grown by the most a smooth union can bulge (k / 4 for the largest
  // blend radius) and a margin.
  box_min_ = Vec3::Constant(std::numeric_limits<float>::max());
  box_max_ = -box_min_;
  const auto grow = [&](const Vec3& lo, const Vec3& hi) {
    box_min_ = box_min_.cwiseMin(lo);
    box_max_ = box_max_.cwiseMax(hi);
  };
  for (const Ellipsoid* e : {&cranium_, &face_, &jaw_, &chin_, &brow_, &cheek_[0], &cheek_[1],
                             &nostrils_, &lips_, &ear_[0], &ear_[1], &eye_[0], &eye_[1], &chest_})
    grow(e->c - e->r, e->c + e->r);
  for (const Capsule* c : {&nose_, &neck_, &shoulder_[0], &shoulder_[1]}) {
    const float r = std::max(c->ra, c->rb);
    grow(c->a.cwiseMin(c->b) - Vec3::Constant(r), c->a.cwiseMax(c->b) + Vec3::Constant(r));
  }
  box_min_ -= Vec3::Constant(0.05f / 4 + 0.01f);
  box_max_ += Vec3::Constant(0.05f / 4 + 0.01f);
  box_min_.y() = std::max(box_min_.y(), bottom - 0.01f);
}

float HeadShape::head_part(const Vec3& p) const {
  const float far_reach = head_bound_ + 0.1f;
  if ((p - head_centre_).squaredNorm() > far_reach * far_reach)
    return (p - head_centre_).norm() - head_bound_;  // a lower bound: nothing of the head is near
  float f = ellipsoid_distance(cranium_, p);
  f = add(f, face_, p, 0.03f);
  f = add(f, jaw_, p, 0.03f);
  // The facial features share one bounding sphere; most points skip them all at once.
  if (!beyond(features_centre_, features_bound_, p, std::max(f, 0.0f) + 0.02f + kSkipMargin)) {
    f = add(f, chin_, p, 0.02f);
    f = add(f, brow_, p, 0.015f);
    f = add(f, cheek_[0], p, 0.015f);
    f = add(f, cheek_[1], p, 0.015f);
    if (!beyond(nose_.a, nose_bound_, p, f + 0.012f + kSkipMargin))
      f = smin(f, capsule_distance(nose_, p), 0.012f);
    f = add(f, nostrils_, p, 0.008f);
    f = add(f, lips_, p, 0.008f);
    f = carve(f, socket_[0], p, 0.008f);
    f = carve(f, socket_[1], p, 0.008f);
    f = add(f, eye_[0], p, 0.004f);
    f = add(f, eye_[1], p, 0.004f);
  }
  f = add(f, ear_[0], p, 0.008f);
  f = add(f, ear_[1], p, 0.008f);
  return f;
}

float HeadShape::body_part(const Vec3& p) const {
  float f = capsule_distance(neck_, p);
  // Shoulders and chest all lie below the shoulder capsules' tops.
  const float top = std::max(shoulder_[0].a.y() + shoulder_[0].ra, chest_.c.y() + chest_.r.y());
  if (p.y() - top >= f + 0.04f + kSkipMargin) return f;
  float g = smin(capsule_distance(shoulder_[0], p), capsule_distance(shoulder_[1], p), 0.04f);
  g = smin(g, ellipsoid_distance(chest_, p), 0.05f);
  return smin(f, g, 0.04f);
}

float HeadShape::distance(const Vec3& p) const {
  const float head = head_part(p);
  // Above the neck's top the body cannot reach the blend (most hair points end here).
  const float f =
      p.y() - body_top_ >= head + 0.03f + kSkipMargin ? head : smin(head, body_part(p), 0.03f);
  return smax(f, bottom_ - p.y(), 0.008f);
}

Vec3 HeadShape::gradient(const Vec3& p) const {
  // Tetrahedral finite differences: four evaluations, second-order accurate.
  constexpr float e = 2e-4f;
  const Vec3 k0(1, -1, -1), k1(-1, -1, 1), k2(-1, 1, -1), k3(1, 1, 1);
  const Vec3 g = k0 * distance(p + e * k0) + k1 * distance(p + e * k1) + k2 * distance(p + e * k2) +
                 k3 * distance(p + e * k3);
  const float n = g.norm();
  return n > 0 && std::isfinite(n) ? Vec3(g / n) : Vec3(0, 1, 0);
}

bool HeadShape::in_hairline(const Vec3& p) const {
  const Vec3 d = p - cranium_.c;
  const float theta = std::atan2(d.x(), d.z());
  // y_h(theta) = c0 + c1 cos(theta) + c2 cos(2 theta) through the front, side and back heights.
  const float c1 = 0.5f * (hairline_front_ - hairline_back_);
  const float mid = 0.5f * (hairline_front_ + hairline_back_);
  const float c0 = 0.5f * (mid + hairline_side_);
  const float c2 = 0.5f * (mid - hairline_side_);
  const float yh = c0 + c1 * std::cos(theta) + c2 * std::cos(2.0f * theta);
  if (d.y() < yh) return false;
  // Keep a bare band around each ear.
  for (const Ellipsoid& ear : ear_) {
    const Vec3 q = (p - ear.c).cwiseProduct(ear.inv_r);
    if (q.cwiseProduct(Vec3(0.8f, 0.9f, 0.8f)).squaredNorm() < 1.0f) return false;
  }
  return true;
}

RegionLabel HeadShape::region(const Vec3& p) const {
  if (p.y() < bottom_ + 0.004f) return RegionLabel::Body;
  if (head_part(p) > body_part(p)) return RegionLabel::Body;
  return in_hairline(p) ? RegionLabel::Scalp : RegionLabel::Face;
}

namespace {

constexpr int kBlock = 4;

geom::ScalarGrid sample_grid(const HeadShape& shape, float h) {
  const Vec3 lo = shape.box_min() - Vec3::Constant(2 * h);
  const Vec3 hi = shape.box_max() + Vec3::Constant(2 * h);
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / h)) + 1;
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / h)) + 1;
  const int nz = static_cast<int>(std::ceil((hi.z() - lo.z()) / h)) + 1;
  const std::size_t nodes = static_cast<std::size_t>(nx) * ny * nz;
  if (nodes > 64'000'000)
    throw std::invalid_argument("HeadParams: resolution gives " + std::to_string(nodes) +
                                " grid nodes (at most 64 million)");
  geom::ScalarGrid g;
  g.allocate(lo, h, nx, ny, nz);

  // Blocks of B^3 nodes far from the surface only need the sign: one evaluation at the block
  // centre settles them. A node of a skipped block is more than h from the surface, so it is
  // never an end of a cell edge the surface crosses (25 % slack for the distance estimate).
  constexpr int B = kBlock;
  const int bx = (g.nx + B - 1) / B, by = (g.ny + B - 1) / B, bz = (g.nz + B - 1) / B;
  const float reach = 1.25f * (0.5f * (B - 1) * h * std::sqrt(3.0f) + h);
  std::vector<float> block_value(static_cast<std::size_t>(bx) * by * bz);
  std::vector<std::uint8_t> block_near(block_value.size());
  tbb::parallel_for(tbb::blocked_range<int>(0, bz), [&](const tbb::blocked_range<int>& r) {
    for (int k = r.begin(); k < r.end(); ++k)
      for (int j = 0; j < by; ++j)
        for (int i = 0; i < bx; ++i) {
          const Vec3 c = lo + h * (Vec3(i, j, k) * B + Vec3::Constant(0.5f * (B - 1)));
          const float v = shape.distance(c);
          const std::size_t b =
              i + static_cast<std::size_t>(bx) * (j + static_cast<std::size_t>(by) * k);
          block_value[b] = v;
          block_near[b] = std::abs(v) <= reach;
        }
  });
  tbb::parallel_for(tbb::blocked_range<int>(0, g.nz), [&](const tbb::blocked_range<int>& r) {
    for (int k = r.begin(); k < r.end(); ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const std::size_t b = i / B + static_cast<std::size_t>(bx) *
                                            (j / B + static_cast<std::size_t>(by) * (k / B));
          float v = block_near[b] ? shape.distance(g.position(i, j, k)) : block_value[b];
          // A zero value would let the surface pass through a node and pinch; nudge it outside.
          if (v == 0.0f) v = 1e-9f;
          g.values[g.index(i, j, k)] = v;
        }
  });
  // The extraction closes the surface only if it stays inside the box: every boundary node must
  // be outside the body.
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j) {
      const bool face = k == 0 || k + 1 == g.nz || j == 0 || j + 1 == g.ny;
      for (int i = 0; i < g.nx; i += face ? 1 : std::max(1, g.nx - 1))
        if (g.values[g.index(i, j, k)] < 0)
          throw std::logic_error("make_head_bust: the surface leaves the sampling box");
    }
  return g;
}

// Newton steps onto the zero level set along a fixed normal n (good enough for the small moves
// here, and one distance evaluation per step).
void project(const HeadShape& shape, Vec3& p, const Vec3& n, int steps) {
  for (int s = 0; s < steps; ++s) {
    const float f = shape.distance(p);
    if (std::abs(f) < 1e-7f) break;
    p -= f * n;
  }
}

}  // namespace

MeshData make_head_bust(const HeadParams& params) {
  if (params.resolution < 8 || params.resolution > 512)
    throw std::invalid_argument("HeadParams: resolution " + std::to_string(params.resolution) +
                                " outside [8, 512]");
  if (params.smoothing_iterations < 0 || params.smoothing_iterations > 100)
    throw std::invalid_argument("HeadParams: smoothing_iterations outside [0, 100]");
  const HeadShape shape(params);
  const geom::ScalarGrid grid =
      sample_grid(shape, params.head_height / static_cast<float>(params.resolution));
  geom::IsoSurface ex = geom::extract_iso_surface(grid);
  std::vector<Vec3>& pts = ex.points;
  const int nv = static_cast<int>(pts.size());

  std::vector<Vec3> normals(pts.size());
  tbb::parallel_for(tbb::blocked_range<int>(0, nv), [&](const tbb::blocked_range<int>& r) {
    for (int v = r.begin(); v < r.end(); ++v) {
      normals[v] = shape.gradient(pts[v]);
      project(shape, pts[v], normals[v], 2);
    }
  });

  if (params.smoothing_iterations > 0) {
    // Vertex neighbourhoods (CSR) from the triangle list.
    std::vector<int> count(pts.size() + 1, 0);
    for (const auto& t : ex.triangles)
      for (int a = 0; a < 3; ++a) count[t[a] + 1] += 2;
    for (std::size_t v = 0; v < pts.size(); ++v) count[v + 1] += count[v];
    std::vector<int> adj(count.back());
    std::vector<int> fill(count.begin(), count.end() - 1);
    for (const auto& t : ex.triangles)
      for (int a = 0; a < 3; ++a) {
        adj[fill[t[a]]++] = t[(a + 1) % 3];
        adj[fill[t[a]]++] = t[(a + 2) % 3];
      }
    // Each neighbour appears twice (once per incident triangle side): the uniform average is
    // unaffected by the duplication, so no dedup is needed.
    std::vector<Vec3> next(pts.size());
    for (int it = 0; it < params.smoothing_iterations; ++it) {
      tbb::parallel_for(tbb::blocked_range<int>(0, nv), [&](const tbb::blocked_range<int>& r) {
        for (int v = r.begin(); v < r.end(); ++v) {
          Vec3 c = Vec3::Zero();
          for (int a = count[v]; a < count[v + 1]; ++a) c += pts[adj[a]];
          c /= static_cast<float>(count[v + 1] - count[v]);
          Vec3 d = c - pts[v];
          d -= d.dot(normals[v]) * normals[v];
          next[v] = pts[v] + 0.5f * d;
        }
      });
      tbb::parallel_for(tbb::blocked_range<int>(0, nv), [&](const tbb::blocked_range<int>& r) {
        for (int v = r.begin(); v < r.end(); ++v) {
          pts[v] = next[v];
          project(shape, pts[v], normals[v], 1);
        }
      });
    }
  }

  MeshData data;
  TriMesh& mesh = data.mesh;
  mesh.request_face_normals();
  mesh.request_vertex_normals();
  mesh.reserve(pts.size(), pts.size() + ex.triangles.size() + 16, ex.triangles.size());
  std::vector<TriMesh::VertexHandle> handles(pts.size());
  for (std::size_t v = 0; v < pts.size(); ++v)
    handles[v] = mesh.add_vertex(TriMesh::Point(pts[v].x(), pts[v].y(), pts[v].z()));
  for (const auto& t : ex.triangles) {
    const auto fh = mesh.add_face(handles[t[0]], handles[t[1]], handles[t[2]]);
    if (!fh.is_valid())
      throw std::runtime_error("make_head_bust: marching produced a non-manifold triangle");
  }
  data.labels.resize(pts.size());
  tbb::parallel_for(tbb::blocked_range<int>(0, nv), [&](const tbb::blocked_range<int>& r) {
    for (int v = r.begin(); v < r.end(); ++v)
      data.labels[v] = static_cast<std::uint8_t>(shape.region(pts[v]));
  });
  data.update_normals();
  return data;
}

}  // namespace ss::synthetic
