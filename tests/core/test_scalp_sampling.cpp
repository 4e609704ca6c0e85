// Tests of scalp root sampling: roots on the labelled faces only, uniform area density (counts
// per area bin within statistical tolerance), blue-noise spacing, determinism and bad input.
#include "core/groom/scalp_sampling.hpp"

#include "core/synthetic/head_mesh.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <nanoflann.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

namespace ss::groom {
namespace {

using Vec3 = Eigen::Vector3f;

const MeshData& demo_head() {
  static const MeshData head = synthetic::make_head_bust();
  return head;
}

// A flat n x n grid of unit squares (two triangles each) in the xz plane, y up; vertices with
// x < split are labelled Scalp, the others Face.
MeshData plane(int n, float split) {
  MeshData m;
  std::vector<TriMesh::VertexHandle> h;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      h.push_back(m.mesh.add_vertex(
          TriMesh::Point(static_cast<float>(i) / n, 0, static_cast<float>(j) / n)));
      m.labels.push_back(static_cast<float>(i) / n <= split ? 1 : 4);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      m.mesh.add_face(h[a], h[c], h[b]);
      m.mesh.add_face(h[b], h[c], h[d]);
    }
  m.update_normals();
  return m;
}

std::vector<Vec3> corners(const MeshData& m, int face) {
  std::vector<Vec3> out;
  for (const auto vh : m.mesh.fv_range(TriMesh::FaceHandle(face))) {
    const auto& q = m.mesh.point(vh);
    out.emplace_back(q[0], q[1], q[2]);
  }
  return out;
}

struct Cloud {
  const PointMatrix* p;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(p->rows()); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const {
    return (*p)(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(d));
  }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};

float min_spacing(const ScalpSamples& s) {
  const Cloud cloud{&s.positions};
  nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>, Cloud, 3,
                                      std::size_t>
      tree(3, cloud);
  tree.buildIndex();
  float best = std::numeric_limits<float>::infinity();
  for (Eigen::Index i = 0; i < s.positions.rows(); ++i) {
    std::size_t idx[2];
    float d2[2];
    const Vec3 p = s.positions.row(i).transpose();
    tree.knnSearch(p.data(), 2, idx, d2);
    best = std::min(best, std::sqrt(d2[1]));
  }
  return best;
}

TEST(ScalpSampling, RootsLieOnTheLabelledFaces) {
  const MeshData& head = demo_head();
  const ScalpSamples s = sample_scalp(head, 3000);
  ASSERT_EQ(s.size(), 3000u);
  ASSERT_EQ(s.positions.rows(), 3000);
  ASSERT_EQ(s.normals.rows(), 3000);
  ASSERT_EQ(s.barycentric.rows(), 3000);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const int f = s.faces[k];
    ASSERT_GE(f, 0);
    ASSERT_LT(f, static_cast<int>(head.mesh.n_faces()));
    for (const auto vh : head.mesh.fv_range(TriMesh::FaceHandle(f)))
      ASSERT_EQ(head.labels[vh.idx()], static_cast<std::uint8_t>(RegionLabel::Scalp));
    const Vec3 w = s.barycentric.row(static_cast<Eigen::Index>(k)).transpose();
    ASSERT_GE(w.minCoeff(), 0.0f);
    ASSERT_NEAR(w.sum(), 1.0f, 1e-5f);
    const auto c = corners(head, f);
    const Vec3 p = w.x() * c[0] + w.y() * c[1] + w.z() * c[2];
    ASSERT_LT((p - Vec3(s.positions.row(static_cast<Eigen::Index>(k)).transpose())).norm(), 1e-6f);
    const Vec3 n = s.normals.row(static_cast<Eigen::Index>(k)).transpose();
    ASSERT_NEAR(n.norm(), 1.0f, 1e-5f);
    const Vec3 fn = (c[1] - c[0]).cross(c[2] - c[0]).normalized();
    ASSERT_GT(n.dot(fn), 0.8f);  // a smooth normal close to the face's own
  }
}

TEST(ScalpSampling, UniformAreaDensityOnThePlane) {
  // Scalp: the left 60 % of a unit square, in 6 x 5 area bins of 0.1 x 0.2.
  const MeshData m = plane(30, 0.6f);
  EXPECT_NEAR(labelled_area(m, RegionLabel::Scalp), 0.6, 1e-6);
  constexpr int K = 6000;
  const ScalpSamples s = sample_scalp(m, K);
  ASSERT_EQ(s.size(), static_cast<std::size_t>(K));
  int bins[6][5] = {};
  for (Eigen::Index k = 0; k < K; ++k) {
    const float x = s.positions(k, 0), z = s.positions(k, 2);
    ASSERT_LE(x, 0.6f + 1e-6f);
    ++bins[std::min(5, static_cast<int>(x / 0.1f))][std::min(4, static_cast<int>(z / 0.2f))];
  }
  // Expected 200 per bin; a Poisson count has sd 14; blue noise is tighter than that.
  for (const auto& col : bins)
    for (int c : col) EXPECT_NEAR(c, 200, 42);
}

TEST(ScalpSampling, UniformAreaDensityOnTheHead) {
  const MeshData& head = demo_head();
  constexpr int K = 8000;
  const ScalpSamples s = sample_scalp(head, K);
  // Bins by azimuth around the vertical axis and by height: each face's area goes to the bin
  // of its centroid, and so do the roots on it.
  const auto bin_of = [](const Vec3& c) {
    const float az = std::atan2(c.x(), c.z());
    const int a = std::min(7, static_cast<int>((az + static_cast<float>(M_PI)) / (2 * M_PI) * 8));
    return a * 2 + (c.y() > 0.06f ? 1 : 0);
  };
  std::vector<double> area(16, 0.0);
  std::vector<int> bin_of_face(head.mesh.n_faces(), -1);
  double total = 0;
  for (const auto fh : head.mesh.faces()) {
    bool scalp = true;
    for (const auto vh : head.mesh.fv_range(fh))
      scalp = scalp && head.labels[vh.idx()] == static_cast<std::uint8_t>(RegionLabel::Scalp);
    if (!scalp) continue;
    const auto c = corners(head, fh.idx());
    const double a = 0.5 * (c[1] - c[0]).cross(c[2] - c[0]).norm();
    const int b = bin_of((c[0] + c[1] + c[2]) / 3);
    bin_of_face[fh.idx()] = b;
    area[b] += a;
    total += a;
  }
  EXPECT_NEAR(total, labelled_area(head, RegionLabel::Scalp), 1e-6);
  std::vector<int> count(16, 0);
  for (std::size_t k = 0; k < s.size(); ++k) ++count[bin_of_face[s.faces[k]]];
  int checked = 0;
  for (int b = 0; b < 16; ++b) {
    const double expected = K * area[b] / total;
    if (expected < 50) continue;
    EXPECT_NEAR(count[b], expected, 4 * std::sqrt(expected) + 2) << "bin " << b;
    ++checked;
  }
  EXPECT_GE(checked, 10);
}

TEST(ScalpSampling, BlueNoiseSpacing) {
  const MeshData& head = demo_head();
  constexpr std::size_t K = 5000;
  const double area = labelled_area(head, RegionLabel::Scalp);
  const double r_max = std::sqrt(area / (2 * std::sqrt(3.0) * K));
  const ScalpSamples blue = sample_scalp(head, K);
  ScalpSamplingOptions white;
  white.candidate_ratio = 1;  // plain stratified samples: no elimination
  const ScalpSamples plain = sample_scalp(head, K, white);
  const float blue_min = min_spacing(blue), plain_min = min_spacing(plain);
  EXPECT_GT(blue_min, 0.5 * r_max);
  EXPECT_LT(plain_min, 0.2 * r_max);
}

TEST(ScalpSampling, Deterministic) {
  const MeshData& head = demo_head();
  const ScalpSamples a = sample_scalp(head, 2000);
  ScalpSamples b;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    b = sample_scalp(head, 2000);
  }
  ASSERT_EQ(a.faces, b.faces);
  EXPECT_EQ(std::memcmp(a.positions.data(), b.positions.data(), sizeof(float) * a.positions.size()),
            0);
  EXPECT_EQ(std::memcmp(a.normals.data(), b.normals.data(), sizeof(float) * a.normals.size()), 0);
  ScalpSamplingOptions other;
  other.seed = 2;
  const ScalpSamples c = sample_scalp(head, 2000, other);
  EXPECT_NE(a.faces, c.faces);
  // Any label can serve as the scalp.
  other.label = RegionLabel::Face;
  EXPECT_EQ(sample_scalp(head, 100, other).size(), 100u);
}

TEST(ScalpSampling, RejectsBadInput) {
  const MeshData& head = demo_head();
  EXPECT_THROW(sample_scalp(head, 0), std::invalid_argument);
  EXPECT_THROW(sample_scalp(head, 5'000'000), std::invalid_argument);
  ScalpSamplingOptions o;
  o.candidate_ratio = 0.5f;
  EXPECT_THROW(sample_scalp(head, 10, o), std::invalid_argument);
  o.candidate_ratio = NAN;
  EXPECT_THROW(sample_scalp(head, 10, o), std::invalid_argument);
  o = {};
  o.label = RegionLabel::Hair;
  EXPECT_THROW(sample_scalp(head, 10, o), std::invalid_argument);
  MeshData unlabelled = plane(4, 1.0f);
  unlabelled.labels.clear();
  EXPECT_THROW(sample_scalp(unlabelled, 10), std::invalid_argument);
  EXPECT_EQ(labelled_area(unlabelled, RegionLabel::Scalp), 0.0);
}

}  // namespace
}  // namespace ss::groom
