// Tests of the procedural demo scene: head mesh, hairstyles, camera ring, guides, scene assembly.
#include "core/synthetic/camera_ring.hpp"
#include "core/synthetic/demo_scene.hpp"
#include "core/synthetic/hairstyle.hpp"
#include "core/synthetic/head_mesh.hpp"
#include "core/synthetic/random.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <stdexcept>
#include <vector>

namespace ss::synthetic {
namespace {

using Vec3 = Eigen::Vector3f;

// The default head and hairstyles, built once for the whole file.
const MeshData& default_head() {
  static const MeshData head = make_head_bust();
  return head;
}
const StrandSetData& default_hair(HairPreset preset) {
  static std::map<HairPreset, StrandSetData> cache;
  auto it = cache.find(preset);
  if (it == cache.end())
    it = cache.emplace(preset, grow_hairstyle(default_head(), hair_params(preset))).first;
  return it->second;
}

std::vector<Vec3> points_of(const MeshData& m) {
  std::vector<Vec3> p;
  p.reserve(m.mesh.n_vertices());
  for (const auto vh : m.mesh.vertices()) {
    const auto& q = m.mesh.point(vh);
    p.emplace_back(q[0], q[1], q[2]);
  }
  return p;
}

std::vector<std::array<int, 3>> triangles_of(const MeshData& m) {
  std::vector<std::array<int, 3>> t;
  t.reserve(m.mesh.n_faces());
  for (const auto fh : m.mesh.faces()) {
    std::array<int, 3> f{};
    int a = 0;
    for (const auto vh : m.mesh.fv_range(fh)) f[a++] = vh.idx();
    EXPECT_EQ(a, 3);
    t.push_back(f);
  }
  return t;
}

template <class M>
bool same_bytes(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(typename M::Scalar) * a.size()) == 0;
}

bool same_hair(const StrandSetData& a, const StrandSetData& b) {
  return a.offsets == b.offsets && same_bytes(a.positions, b.positions) &&
         same_bytes(a.colors, b.colors) && same_bytes(a.root_normals, b.root_normals);
}

// Closest point on a triangle, by projection and clamping to the edges (independent of the
// implementation under test).
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double nn = n.squaredNorm();
  if (nn > 0) {
    const Eigen::Vector3d q = p - n * (n.dot(p - a) / nn);
    const double w0 = (b - q).cross(c - q).dot(n), w1 = (c - q).cross(a - q).dot(n),
                 w2 = (a - q).cross(b - q).dot(n);
    if (w0 >= 0 && w1 >= 0 && w2 >= 0) return (p - q).norm();
  }
  const auto segment = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    const Eigen::Vector3d d = v - u;
    const double t = std::clamp(d.dot(p - u) / std::max(d.squaredNorm(), 1e-300), 0.0, 1.0);
    return (u + t * d - p).norm();
  };
  return std::min({segment(a, b), segment(b, c), segment(c, a)});
}

// Triangles binned on a uniform 3D grid by bounding box, for nearest-surface queries.
class TriangleGrid {
 public:
  TriangleGrid(const std::vector<Vec3>& p, const std::vector<std::array<int, 3>>& t, float cell)
      : p_(p), t_(t), cell_(cell) {
    lo_ = Vec3::Constant(1e9f);
    Vec3 hi = Vec3::Constant(-1e9f);
    for (const Vec3& q : p) {
      lo_ = lo_.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    for (int d = 0; d < 3; ++d) n_[d] = static_cast<int>((hi[d] - lo_[d]) / cell) + 1;
    cells_.resize(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2]);
    for (std::size_t f = 0; f < t.size(); ++f) {
      Vec3 a = p[t[f][0]], b = a;
      for (int k = 1; k < 3; ++k) {
        a = a.cwiseMin(p[t[f][k]]);
        b = b.cwiseMax(p[t[f][k]]);
      }
      const auto i0 = index(a), i1 = index(b);
      for (int z = i0[2]; z <= i1[2]; ++z)
        for (int y = i0[1]; y <= i1[1]; ++y)
          for (int x = i0[0]; x <= i1[0]; ++x) cells_[flat(x, y, z)].push_back(static_cast<int>(f));
    }
  }
  // Distance from q to the closest triangle accepted by `keep` within one cell of q (infinity
  // when none is that close).
  template <class Keep>
  double distance(const Vec3& q, Keep keep) const {
    const auto c = index(q);
    double best = std::numeric_limits<double>::infinity();
    for (int z = std::max(0, c[2] - 1); z <= std::min(n_[2] - 1, c[2] + 1); ++z)
      for (int y = std::max(0, c[1] - 1); y <= std::min(n_[1] - 1, c[1] + 1); ++y)
        for (int x = std::max(0, c[0] - 1); x <= std::min(n_[0] - 1, c[0] + 1); ++x)
          for (int f : cells_[flat(x, y, z)]) {
            if (!keep(f)) continue;
            best = std::min(best, point_triangle_distance(
                                      q.cast<double>(), p_[t_[f][0]].cast<double>(),
                                      p_[t_[f][1]].cast<double>(), p_[t_[f][2]].cast<double>()));
          }
    return best;
  }

 private:
  std::array<int, 3> index(const Vec3& q) const {
    std::array<int, 3> i;
    for (int d = 0; d < 3; ++d)
      i[d] = std::clamp(static_cast<int>((q[d] - lo_[d]) / cell_), 0, n_[d] - 1);
    return i;
  }
  std::size_t flat(int x, int y, int z) const {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(n_[0]) * (y + static_cast<std::size_t>(n_[1]) * z);
  }
  const std::vector<Vec3>& p_;
  const std::vector<std::array<int, 3>>& t_;
  float cell_;
  Vec3 lo_;
  int n_[3];
  std::vector<std::vector<int>> cells_;
};

// Ray-parity inside test against a closed triangle mesh along one coordinate axis: triangles are
// binned on the plane of the two other axes; a point is inside when an axis-parallel ray towards
// +axis crosses the surface an odd number of times.
class ParityCounter {
 public:
  ParityCounter(const std::vector<Vec3>& p, const std::vector<std::array<int, 3>>& t, int axis,
                double cell)
      : p_(p), t_(t), axis_(axis), u_((axis + 1) % 3), v_((axis + 2) % 3), cell_(cell) {
    lo_u_ = lo_v_ = 1e9;
    double hi_u = -1e9, hi_v = -1e9;
    for (const Vec3& q : p) {
      lo_u_ = std::min<double>(lo_u_, q[u_]);
      lo_v_ = std::min<double>(lo_v_, q[v_]);
      hi_u = std::max<double>(hi_u, q[u_]);
      hi_v = std::max<double>(hi_v, q[v_]);
    }
    nu_ = static_cast<int>((hi_u - lo_u_) / cell) + 1;
    nv_ = static_cast<int>((hi_v - lo_v_) / cell) + 1;
    bins_.resize(static_cast<std::size_t>(nu_) * nv_);
    for (std::size_t f = 0; f < t.size(); ++f) {
      double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
      for (int k = 0; k < 3; ++k) {
        u0 = std::min<double>(u0, p[t[f][k]][u_]);
        u1 = std::max<double>(u1, p[t[f][k]][u_]);
        v0 = std::min<double>(v0, p[t[f][k]][v_]);
        v1 = std::max<double>(v1, p[t[f][k]][v_]);
      }
      for (int j = bin_v(v0); j <= bin_v(v1); ++j)
        for (int i = bin_u(u0); i <= bin_u(u1); ++i)
          bins_[i + static_cast<std::size_t>(nu_) * j].push_back(static_cast<int>(f));
    }
  }
  // Crossings of the ray from q towards +axis; -1 when the ray grazes an edge or vertex.
  int crossings(const Vec3& q) const {
    const double qu = q[u_], qv = q[v_];
    if (qu < lo_u_ || qv < lo_v_) return 0;
    const int i = bin_u(qu), j = bin_v(qv);
    if (i >= nu_ || j >= nv_) return 0;
    int count = 0;
    for (int f : bins_[i + static_cast<std::size_t>(nu_) * j]) {
      const Vec3& a = p_[t_[f][0]];
      const Vec3& b = p_[t_[f][1]];
      const Vec3& c = p_[t_[f][2]];
      const double e0 = edge(b, c, qu, qv), e1 = edge(c, a, qu, qv), e2 = edge(a, b, qu, qv);
      const bool pos = e0 > 0 && e1 > 0 && e2 > 0, neg = e0 < 0 && e1 < 0 && e2 < 0;
      if (!pos && !neg) {
        const bool touching = (e0 == 0 || e1 == 0 || e2 == 0) &&
                              ((e0 >= 0 && e1 >= 0 && e2 >= 0) || (e0 <= 0 && e1 <= 0 && e2 <= 0));
        if (touching) return -1;
        continue;
      }
      const double s = e0 + e1 + e2;
      const double x = (e0 * a[axis_] + e1 * b[axis_] + e2 * c[axis_]) / s;
      if (x > q[axis_]) ++count;
    }
    return count;
  }

 private:
  double edge(const Vec3& a, const Vec3& b, double qu, double qv) const {
    return (double(b[u_]) - a[u_]) * (qv - a[v_]) - (double(b[v_]) - a[v_]) * (qu - a[u_]);
  }
  int bin_u(double u) const {
    return std::clamp(static_cast<int>((u - lo_u_) / cell_), 0, nu_ - 1);
  }
  int bin_v(double v) const {
    return std::clamp(static_cast<int>((v - lo_v_) / cell_), 0, nv_ - 1);
  }
  const std::vector<Vec3>& p_;
  const std::vector<std::array<int, 3>>& t_;
  int axis_, u_, v_;
  double cell_, lo_u_, lo_v_;
  int nu_, nv_;
  std::vector<std::vector<int>> bins_;
};

// Inside the mesh by the majority of three axis rays (a grazing ray abstains).
class InsideTest {
 public:
  InsideTest(const std::vector<Vec3>& p, const std::vector<std::array<int, 3>>& t)
      : rays_{ParityCounter(p, t, 0, 0.004), ParityCounter(p, t, 1, 0.004),
              ParityCounter(p, t, 2, 0.004)} {}
  bool inside(const Vec3& q) const {
    int in = 0, out = 0;
    for (const auto& r : rays_) {
      const int c = r.crossings(q);
      if (c < 0) continue;
      (c % 2 ? in : out)++;
    }
    return in > out;
  }

 private:
  std::array<ParityCounter, 3> rays_;
};

double polyline_length(const StrandSetData& h, std::size_t s) {
  double l = 0;
  for (std::uint32_t k = h.offsets[s] + 1; k < h.offsets[s + 1]; ++k)
    l += (h.positions.row(k) - h.positions.row(k - 1)).norm();
  return l;
}

// Mean angle (radians) between consecutive segments over all strands.
double mean_turning(const StrandSetData& h) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t s = 0; s < h.strand_count(); ++s)
    for (std::uint32_t k = h.offsets[s] + 1; k + 1 < h.offsets[s + 1]; ++k) {
      const Eigen::Vector3d a =
          (h.positions.row(k) - h.positions.row(k - 1)).cast<double>().transpose();
      const Eigen::Vector3d b =
          (h.positions.row(k + 1) - h.positions.row(k)).cast<double>().transpose();
      sum += std::atan2(a.cross(b).norm(), a.dot(b));
      ++n;
    }
  return sum / static_cast<double>(n);
}

TEST(SyntheticRandom, StreamsAreDeterministicAndDistinct) {
  Rng a(7, 3), b(7, 3), c(7, 4), d(8, 3);
  const std::uint64_t x = a.next_u64();
  EXPECT_EQ(x, b.next_u64());
  EXPECT_NE(x, c.next_u64());
  EXPECT_NE(x, d.next_u64());
  Rng u(1);
  double sum = 0;
  for (int i = 0; i < 100000; ++i) {
    const float f = u.uniform();
    ASSERT_GE(f, 0.0f);
    ASSERT_LT(f, 1.0f);
    sum += f;
  }
  EXPECT_NEAR(sum / 100000, 0.5, 0.01);
}

// Closed (no boundary edge), manifold at every vertex, Euler characteristic 2 (a sphere).
void expect_closed_sphere(const MeshData& head) {
  const TriMesh& m = head.mesh;
  ASSERT_GT(m.n_faces(), 0u);
  for (const auto heh : m.halfedges()) ASSERT_FALSE(m.is_boundary(heh)) << "open edge";
  for (const auto vh : m.vertices()) ASSERT_TRUE(m.is_manifold(vh)) << "vertex " << vh.idx();
  const long euler = static_cast<long>(m.n_vertices()) - static_cast<long>(m.n_edges()) +
                     static_cast<long>(m.n_faces());
  EXPECT_EQ(euler, 2);
  EXPECT_EQ(head.labels.size(), m.n_vertices());
}

TEST(SyntheticHead, ClosedOrientedManifoldOfGenusZero) {
  const MeshData& head = default_head();
  const TriMesh& m = head.mesh;
  EXPECT_GE(m.n_faces(), 20000u);
  EXPECT_LE(m.n_faces(), 60000u);
  expect_closed_sphere(head);
  // Outward orientation: positive enclosed volume, of a plausible size for a head and bust.
  const auto p = points_of(head);
  double volume = 0;
  for (const auto& t : triangles_of(head))
    volume += p[t[0]].cast<double>().dot(p[t[1]].cast<double>().cross(p[t[2]].cast<double>())) / 6;
  EXPECT_GT(volume, 0.010);
  EXPECT_LT(volume, 0.040);
  // No degenerate triangles, finite unit normals.
  for (const auto fh : m.faces()) {
    const auto n = m.normal(fh);
    ASSERT_NEAR(n.norm(), 1.0f, 1e-3f) << "face " << fh.idx();
  }
  for (const auto vh : m.vertices()) ASSERT_NEAR(m.normal(vh).norm(), 1.0f, 1e-3f);
}

TEST(SyntheticHead, DimensionsLabelsAndSurface) {
  const MeshData& head = default_head();
  ASSERT_TRUE(head.has_labels());
  EXPECT_GT(head.count_label(RegionLabel::Scalp), 1000u);
  EXPECT_GT(head.count_label(RegionLabel::Face), 1000u);
  EXPECT_GT(head.count_label(RegionLabel::Body), 1000u);
  EXPECT_EQ(head.count_label(RegionLabel::Scalp) + head.count_label(RegionLabel::Face) +
                head.count_label(RegionLabel::Body),
            head.mesh.n_vertices());

  const auto p = points_of(head);
  Vec3 lo = Vec3::Constant(1e9f), hi = Vec3::Constant(-1e9f);
  Vec3 scalp_lo = lo, scalp_hi = hi;
  float face_front = -1, chin = 1;
  for (std::size_t v = 0; v < p.size(); ++v) {
    lo = lo.cwiseMin(p[v]);
    hi = hi.cwiseMax(p[v]);
    if (head.labels[v] == static_cast<std::uint8_t>(RegionLabel::Scalp)) {
      scalp_lo = scalp_lo.cwiseMin(p[v]);
      scalp_hi = scalp_hi.cwiseMax(p[v]);
    }
    if (head.labels[v] == static_cast<std::uint8_t>(RegionLabel::Face)) {
      face_front = std::max(face_front, p[v].z());
      if (std::abs(p[v].x()) < 0.02f && p[v].z() > 0.03f) chin = std::min(chin, p[v].y());
    }
  }
  // Metres, y up, bust down to about -0.45 with shoulders about 0.40 wide.
  EXPECT_NEAR(lo.y(), -0.45f, 0.01f);
  EXPECT_NEAR(hi.x() - lo.x(), 0.40f, 0.03f);
  // Head about 0.23 m tall (crown to chin) and 0.16 m wide, centred on the origin.
  EXPECT_NEAR(hi.y() - chin, 0.23f, 0.015f);
  EXPECT_NEAR(scalp_hi.x() - scalp_lo.x(), 0.16f, 0.02f);
  EXPECT_NEAR(0.5f * (scalp_hi.x() + scalp_lo.x()), 0.0f, 0.005f);
  EXPECT_GT(scalp_lo.y(), -0.12f);  // the scalp is on the head, not the body
  // The face looks towards +z: the nose is the frontmost point, the scalp reaches the back.
  EXPECT_GT(face_front, 0.1f);
  EXPECT_NEAR(face_front, hi.z(), 1e-6f);
  EXPECT_LT(scalp_lo.z(), -0.09f);

  // Vertices lie on the analytic surface the mesh was built from.
  const HeadShape shape(HeadParams{});
  for (std::size_t v = 0; v < p.size(); v += 7) ASSERT_LT(std::abs(shape.distance(p[v])), 2e-4f);
}

TEST(SyntheticHead, DeterministicFromSeed) {
  HeadParams a;
  a.resolution = 24;
  const MeshData m1 = make_head_bust(a), m2 = make_head_bust(a);
  ASSERT_EQ(m1.mesh.n_vertices(), m2.mesh.n_vertices());
  const auto p1 = points_of(m1), p2 = points_of(m2);
  EXPECT_EQ(std::memcmp(p1.data(), p2.data(), p1.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(m1.labels, m2.labels);
  EXPECT_EQ(triangles_of(m1), triangles_of(m2));
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const MeshData serial = make_head_bust(a);
    const auto ps = points_of(serial);
    ASSERT_EQ(ps.size(), p1.size());
    EXPECT_EQ(std::memcmp(ps.data(), p1.data(), p1.size() * sizeof(Vec3)), 0);
    EXPECT_EQ(triangles_of(serial), triangles_of(m1));
  }
  HeadParams b = a;
  b.seed = 2;
  const auto pb = points_of(make_head_bust(b));
  EXPECT_TRUE(pb.size() != p1.size() ||
              std::memcmp(pb.data(), p1.data(), p1.size() * sizeof(Vec3)) != 0);
}

TEST(SyntheticHead, ClosedForOtherSeedsSizesAndResolutions) {
  for (std::uint64_t seed = 2; seed <= 5; ++seed) {
    HeadParams p;
    p.seed = seed;
    p.resolution = 20 + 7 * static_cast<int>(seed);
    SCOPED_TRACE(seed);
    expect_closed_sphere(make_head_bust(p));
  }
  HeadParams narrow;
  narrow.shoulder_width = 0.25f;
  narrow.head_width = 0.14f;
  narrow.resolution = 32;
  const MeshData m = make_head_bust(narrow);
  expect_closed_sphere(m);
  float lo = 1, hi = -1;
  for (const auto vh : m.mesh.vertices()) {
    lo = std::min(lo, m.mesh.point(vh)[0]);
    hi = std::max(hi, m.mesh.point(vh)[0]);
  }
  EXPECT_NEAR(hi - lo, 0.25f, 0.03f);
  HeadParams big;
  big.head_height = 0.30f;
  big.shoulder_width = 0.6f;
  big.bust_bottom = -0.6f;
  big.resolution = 32;
  expect_closed_sphere(make_head_bust(big));
}

TEST(SyntheticHead, RejectsBadParameters) {
  HeadParams p;
  p.resolution = 0;
  EXPECT_THROW(make_head_bust(p), std::invalid_argument);
  p = HeadParams{};
  p.head_height = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(make_head_bust(p), std::invalid_argument);
  p = HeadParams{};
  p.bust_bottom = 0.0f;
  EXPECT_THROW(make_head_bust(p), std::invalid_argument);
  p = HeadParams{};
  p.shoulder_width = 5.0f;
  EXPECT_THROW(make_head_bust(p), std::invalid_argument);
  p = HeadParams{};
  p.resolution = 512;  // far too many grid nodes
  EXPECT_THROW(make_head_bust(p), std::invalid_argument);
}

TEST(SyntheticHair, PresetNames) {
  for (HairPreset p : {HairPreset::Straight, HairPreset::Wavy, HairPreset::Curly}) {
    HairPreset q = HairPreset::Straight;
    ASSERT_TRUE(parse_hair_preset(hair_preset_name(p), &q));
    EXPECT_EQ(p, q);
    EXPECT_EQ(hair_params(p).preset, p);
  }
  EXPECT_STREQ(hair_preset_name(HairPreset::Curly), "curly");
  HairPreset q = HairPreset::Wavy;
  EXPECT_FALSE(parse_hair_preset("frizzy", &q));
  EXPECT_EQ(q, HairPreset::Wavy);
}

TEST(SyntheticHair, SizesAndValidity) {
  for (HairPreset preset : {HairPreset::Straight, HairPreset::Wavy, HairPreset::Curly}) {
    const StrandSetData& h = default_hair(preset);
    EXPECT_EQ(h.validate(), "");
    ASSERT_EQ(h.strand_count(), 10000u);
    for (std::size_t s = 0; s < h.strand_count(); ++s) ASSERT_EQ(h.strand_size(s), 100u);
    ASSERT_EQ(h.root_normals.rows(), 10000);
    ASSERT_EQ(h.colors.rows(), h.positions.rows());
    EXPECT_GE(h.colors.minCoeff(), 0.0f);
    EXPECT_LE(h.colors.maxCoeff(), 1.0f);
    // Brown: red over green over blue, with some per-strand variation.
    const Eigen::Vector3f mean = h.colors.colwise().mean().transpose();
    EXPECT_GT(mean.x(), mean.y());
    EXPECT_GT(mean.y(), mean.z());
    float lo = 1, hi = 0;
    for (std::size_t s = 0; s < h.strand_count(); ++s) {
      lo = std::min(lo, h.colors(h.offsets[s], 1));
      hi = std::max(hi, h.colors(h.offsets[s], 1));
    }
    EXPECT_GT(hi - lo, 0.005f);
    for (Eigen::Index s = 0; s < h.root_normals.rows(); ++s)
      ASSERT_NEAR(h.root_normals.row(s).norm(), 1.0f, 1e-4f);
  }
}

TEST(SyntheticHair, DeterministicAcrossRunsSeedsAndThreads) {
  HairParams p = hair_params(HairPreset::Curly);
  p.strands = 2000;
  const MeshData& head = default_head();
  const StrandSetData a = grow_hairstyle(head, p), b = grow_hairstyle(head, p);
  EXPECT_TRUE(same_hair(a, b));
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    EXPECT_TRUE(same_hair(a, grow_hairstyle(head, p)));
  }
  HairParams q = p;
  q.seed = 2;
  EXPECT_FALSE(same_hair(a, grow_hairstyle(head, q)));
}

TEST(SyntheticHair, RootsOnTheScalpSurface) {
  const MeshData& head = default_head();
  const auto p = points_of(head);
  const auto t = triangles_of(head);
  const TriangleGrid grid(p, t, 0.01f);
  const auto scalp = static_cast<std::uint8_t>(RegionLabel::Scalp);
  const auto scalp_face = [&](int f) {
    return head.labels[t[f][0]] == scalp && head.labels[t[f][1]] == scalp &&
           head.labels[t[f][2]] == scalp;
  };
  for (HairPreset preset : {HairPreset::Straight, HairPreset::Curly}) {
    const StrandSetData& h = default_hair(preset);
    for (std::size_t s = 0; s < h.strand_count(); ++s) {
      const Vec3 r = h.root(s);
      ASSERT_LT(grid.distance(r, [](int) { return true; }), 1e-3) << "strand " << s;
      ASSERT_LT(grid.distance(r, scalp_face), 1e-5) << "strand " << s << " not on a scalp face";
      // The root normal points out of the head.
      const Vec3 n = h.root_normals.row(static_cast<Eigen::Index>(s)).transpose();
      ASSERT_GT(n.dot(r - Vec3(0, 0, -0.01f)), 0.0f);
    }
  }
}

TEST(SyntheticHair, NoPointInsideTheHead) {
  const MeshData& head = default_head();
  const auto p = points_of(head);
  const auto t = triangles_of(head);
  const InsideTest inside(p, t);
  // The test itself: points just inside and outside the surface along the normal.
  for (std::size_t v = 0; v < p.size(); v += 97) {
    const auto n = head.mesh.normal(TriMesh::VertexHandle(static_cast<int>(v)));
    const Vec3 nv(n[0], n[1], n[2]);
    ASSERT_TRUE(inside.inside(p[v] - 0.003f * nv)) << "vertex " << v;
    ASSERT_FALSE(inside.inside(p[v] + 0.003f * nv)) << "vertex " << v;
  }
  const HeadShape shape(HeadParams{});
  for (HairPreset preset : {HairPreset::Straight, HairPreset::Wavy, HairPreset::Curly}) {
    const StrandSetData& h = default_hair(preset);
    const float clearance = hair_params(preset).clearance;
    const std::size_t step = preset == HairPreset::Straight ? 1 : 3;
    for (std::size_t s = 0; s < h.strand_count(); s += step)
      for (std::uint32_t k = h.offsets[s] + 1; k < h.offsets[s + 1]; ++k) {
        const Vec3 q = h.positions.row(k).transpose();
        ASSERT_GE(shape.distance(q), 0.9f * clearance)
            << hair_preset_name(preset) << " point " << k;
        ASSERT_FALSE(inside.inside(q)) << hair_preset_name(preset) << " point " << k;
      }
  }
}

TEST(SyntheticHair, LooksLikeHair) {
  double turning[3];
  for (HairPreset preset : {HairPreset::Straight, HairPreset::Wavy, HairPreset::Curly}) {
    const StrandSetData& h = default_hair(preset);
    double length = 0, drop = 0;
    std::size_t in_front_of_face = 0, below_root = 0;
    for (std::size_t s = 0; s < h.strand_count(); ++s) {
      length += polyline_length(h, s);
      const Vec3 root = h.root(s);
      const Vec3 tip = h.positions.row(h.offsets[s + 1] - 1).transpose();
      drop += root.y() - tip.y();
      below_root += tip.y() < root.y();
      for (std::uint32_t k = h.offsets[s]; k < h.offsets[s + 1]; ++k) {
        const Vec3 q = h.positions.row(k).transpose();
        // Eyes to chin, in front of the face.
        if (std::abs(q.x()) < 0.04f && q.y() < 0.03f && q.y() > -0.12f && q.z() > 0.05f)
          ++in_front_of_face;
      }
    }
    length /= static_cast<double>(h.strand_count());
    drop /= static_cast<double>(h.strand_count());
    SCOPED_TRACE(hair_preset_name(preset));
    EXPECT_GE(length, 0.15);
    EXPECT_LE(length, 0.35);
    EXPECT_GT(drop, 0.08);  // gravity: tips hang well below the roots
    EXPECT_GT(below_root, h.strand_count() * 95 / 100);
    EXPECT_LT(in_front_of_face, h.point_count() / 2000);
    turning[static_cast<int>(preset)] = mean_turning(h);
  }
  EXPECT_GT(turning[2], 3.0 * turning[0]);  // curly clearly curlier than straight
  EXPECT_GT(turning[1], turning[0]);
}

TEST(SyntheticHair, RejectsBadInput) {
  const MeshData& head = default_head();
  HairParams p = hair_params(HairPreset::Straight);
  p.strands = 10;
  HairParams bad = p;
  bad.length = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(grow_hairstyle(head, bad), std::invalid_argument);
  bad = p;
  bad.points_per_strand = 1;
  EXPECT_THROW(grow_hairstyle(head, bad), std::invalid_argument);
  MeshData unlabelled;
  unlabelled.mesh = head.mesh;
  EXPECT_THROW(grow_hairstyle(unlabelled, p), std::invalid_argument);
  MeshData bald = head;
  std::replace(bald.labels.begin(), bald.labels.end(),
               static_cast<std::uint8_t>(RegionLabel::Scalp),
               static_cast<std::uint8_t>(RegionLabel::Face));
  EXPECT_THROW(grow_hairstyle(bald, p), std::invalid_argument);
  // A mesh built from other head parameters than the collision shape.
  bad = p;
  bad.head.head_width = 0.19f;
  EXPECT_THROW(grow_hairstyle(head, bad), std::invalid_argument);
}

TEST(SyntheticCameras, RingLooksAtTheTarget) {
  const Eigen::Vector3d target(0, -0.05, 0);
  const CameraRigData rig = make_camera_ring();
  ASSERT_GE(rig.cameras.size(), 16u);
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    const Camera& c = rig.cameras[i];
    char name[32];
    std::snprintf(name, sizeof name, "cam_%02zu", i);
    EXPECT_EQ(c.name, name);
    EXPECT_TRUE(c.image_path.empty());
    EXPECT_EQ(c.width, 640);
    EXPECT_EQ(c.height, 480);
    EXPECT_NEAR(2 * std::atan(0.5 * c.width / c.fx), 0.7, 1e-9);
    const Eigen::Matrix3d r = c.rotation.toRotationMatrix();
    EXPECT_NEAR(r.determinant(), 1.0, 1e-9);
    EXPECT_NEAR((c.center() - target).norm(), std::hypot(1.0, 0.1), 1e-9);
    EXPECT_NEAR(c.center().y() - target.y(), 0.1, 1e-9);
    // Looks at the target: it projects to the image centre, in front of the camera.
    const Eigen::Vector3d cam = r * target + c.translation;
    EXPECT_GT(cam.z(), 0);
    const Eigen::Vector2d px = c.project(target);
    EXPECT_NEAR(px.x(), 320, 1e-6);
    EXPECT_NEAR(px.y(), 240, 1e-6);
    // The whole head is in view and upright (y down in the image).
    const Eigen::Vector2d top = c.project({0, 0.12, 0}), chin = c.project({0, -0.13, 0});
    EXPECT_GT(top.y(), 0);
    EXPECT_LT(chin.y(), c.height);
    EXPECT_LT(top.y(), chin.y());
  }
  // cam_00 faces the front of the head; the ring goes all the way round.
  EXPECT_GT(rig.cameras[0].center().z(), 0.9);
  EXPECT_LT(rig.cameras[8].center().z(), -0.9);
  EXPECT_THROW(make_camera_ring(0), std::invalid_argument);
  EXPECT_THROW(make_camera_ring(16, -1.0), std::invalid_argument);
  EXPECT_THROW(make_camera_ring(16, 1.0, 0.1, target, 640, 480, 4.0), std::invalid_argument);
}

TEST(SyntheticGuides, FarthestPointGuidesBoundToTheHead) {
  const MeshData& head = default_head();
  const StrandSetData& hair = default_hair(HairPreset::Wavy);
  const GuideSetData g = pick_guides(hair, head, 42, 48);
  EXPECT_EQ(g.mesh, 42u);
  ASSERT_EQ(g.curves.strand_count(), 48u);
  EXPECT_EQ(g.curves.validate(), "");
  ASSERT_EQ(g.root_faces.size(), 48u);
  ASSERT_EQ(g.root_barycentric.rows(), 48);
  ASSERT_EQ(g.guide_colors.rows(), 48);
  const auto p = points_of(head);
  const auto t = triangles_of(head);
  float closest = 1;
  for (std::size_t i = 0; i < 48; ++i) {
    ASSERT_GE(g.root_faces[i], 0);
    ASSERT_LT(static_cast<std::size_t>(g.root_faces[i]), t.size());
    const auto& f = t[g.root_faces[i]];
    const Eigen::Vector3f w = g.root_barycentric.row(static_cast<Eigen::Index>(i)).transpose();
    EXPECT_NEAR(w.sum(), 1.0f, 1e-5f);
    EXPECT_GE(w.minCoeff(), 0.0f);
    const Vec3 bound = w.x() * p[f[0]] + w.y() * p[f[1]] + w.z() * p[f[2]];
    EXPECT_LT((bound - g.curves.root(i)).norm(), 1e-5f);
    // Each guide is one of the strands.
    EXPECT_EQ(g.curves.strand_size(i), 100u);
    for (std::size_t j = 0; j < i; ++j)
      closest = std::min(closest, (g.curves.root(i) - g.curves.root(j)).norm());
  }
  EXPECT_GT(closest, 0.012f);  // spread over the scalp
  EXPECT_THROW(pick_guides(StrandSetData{}, head, 1), std::invalid_argument);
}

TEST(SyntheticDemo, BuildsTheSceneQuickly) {
  Scene scene;
  const auto start = std::chrono::steady_clock::now();
  const DemoNodes nodes = build_demo_scene(scene, HairPreset::Curly, 5);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::printf("build_demo_scene (curly, 10000 x 100): %.1f ms\n", ms);
  RecordProperty("build_ms", static_cast<int>(ms));
  ASSERT_EQ(scene.size(), 4u);
  const Node* head = scene.find(nodes.head);
  const Node* hair = scene.find(nodes.hair);
  const Node* guides = scene.find(nodes.guides);
  const Node* cameras = scene.find(nodes.cameras);
  ASSERT_TRUE(head && hair && guides && cameras);
  EXPECT_EQ(head->name, "Head");
  EXPECT_EQ(head->kind, NodeKind::Mesh);
  EXPECT_EQ(hair->name, "Hair");
  EXPECT_EQ(hair->kind, NodeKind::StrandSet);
  EXPECT_EQ(guides->name, "Guides");
  EXPECT_EQ(guides->kind, NodeKind::GuideSet);
  EXPECT_TRUE(guides->visible);  // workspaces choose whether to draw guides
  EXPECT_TRUE(hair->visible);
  EXPECT_EQ(cameras->name, "Cameras");
  EXPECT_EQ(cameras->kind, NodeKind::CameraRig);
  EXPECT_EQ(guides->as<GuideSetData>()->mesh, nodes.head);
  EXPECT_EQ(hair->as<StrandSetData>()->strand_count(), 10000u);
  EXPECT_GE(cameras->as<CameraRigData>()->cameras.size(), 16u);

  // Same preset and seed, same scene content.
  Scene again;
  const DemoNodes n2 = build_demo_scene(again, HairPreset::Curly, 5);
  EXPECT_TRUE(same_hair(*hair->as<StrandSetData>(), *again.find(n2.hair)->as<StrandSetData>()));
}

}  // namespace
}  // namespace ss::synthetic
