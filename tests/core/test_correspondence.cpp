#include "core/scan/correspondence.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace {

using ss::scan::CorrespondenceOptions;
using ss::scan::find_correspondences;
using ss::scan::MeshPointIndex;
using ss::scan::ViewMesh;

// A w x h grid of vertices on the plane z = depth, spacing s, normals towards a camera at the
// origin (-z), two triangles per quad.
ViewMesh grid(int w, int h, float s, float depth) {
  ViewMesh m;
  m.width = w;
  m.height = h;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      m.points.emplace_back((u - w / 2) * s, (v - h / 2) * s, depth);
      m.normals.emplace_back(0, 0, -1);
      m.pixel.push_back(v * w + u);
      m.depth_variance.push_back(0);
      m.amplitude.push_back(1);
      m.hair.push_back(0);
    }
  for (int v = 0; v + 1 < h; ++v)
    for (int u = 0; u + 1 < w; ++u) {
      const int a = v * w + u, b = a + 1, c = a + w, d = c + 1;
      m.triangles.push_back({a, c, b});
      m.triangles.push_back({b, c, d});
    }
  return m;
}

TEST(Correspondence, BoundaryIsEdgesUsedOnce) {
  const ViewMesh m = grid(6, 5, 0.01f, 1.0f);
  const MeshPointIndex index(m, Eigen::Isometry3d::Identity());
  for (int v = 0; v < 5; ++v)
    for (int u = 0; u < 6; ++u) {
      const bool border = u == 0 || v == 0 || u == 5 || v == 4;
      EXPECT_EQ(index.boundary()[v * 6 + u], border ? 1 : 0) << u << "," << v;
    }
}

TEST(Correspondence, IndexPlacesPointsAndNormalsInCommonFrame) {
  const ViewMesh m = grid(4, 4, 0.01f, 1.0f);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.rotate(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()));
  pose.pretranslate(Eigen::Vector3d(0.1, -0.2, 0.3));
  const MeshPointIndex index(m, pose);
  for (std::size_t i = 0; i < m.size(); ++i) {
    const Eigen::Vector3d expected = pose * m.points[i].cast<double>();
    EXPECT_LT((index.points()[i].cast<double>() - expected).norm(), 1e-6);
    const Eigen::Vector3d n = pose.linear() * m.normals[i].cast<double>();
    EXPECT_LT((index.normals()[i].cast<double>() - n).norm(), 1e-6);
  }
}

TEST(Correspondence, NearestMatchesBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uni(-0.5f, 0.5f);
  ViewMesh m;
  for (int i = 0; i < 2000; ++i) {
    m.points.emplace_back(uni(rng), uni(rng), 1.0f + uni(rng));
    m.normals.emplace_back(0, 0, -1);
  }
  const MeshPointIndex index(m, Eigen::Isometry3d::Identity());
  for (int q = 0; q < 300; ++q) {
    const Eigen::Vector3f p(uni(rng), uni(rng), 1.0f + uni(rng));
    int best = -1;
    float best_d = INFINITY;
    for (std::size_t i = 0; i < m.size(); ++i) {
      const float d = (m.points[i] - p).squaredNorm();
      if (d < best_d) best_d = d, best = int(i);
    }
    float d2 = -1;
    const int j = index.nearest(p, &d2);
    ASSERT_GE(j, 0);
    EXPECT_FLOAT_EQ(d2, best_d);
    EXPECT_FLOAT_EQ((m.points[j] - p).squaredNorm(), best_d);
    (void)best;
  }
}

TEST(Correspondence, EmptyIndexAndNonFiniteQueryGiveNoVertex) {
  const ViewMesh empty;
  const MeshPointIndex index(empty, Eigen::Isometry3d::Identity());
  float d2 = 0;
  EXPECT_EQ(index.nearest(Eigen::Vector3f(0, 0, 1), &d2), -1);
  EXPECT_TRUE(std::isinf(d2));
  const ViewMesh m = grid(3, 3, 0.01f, 1.0f);
  const MeshPointIndex full(m, Eigen::Isometry3d::Identity());
  EXPECT_EQ(full.nearest(Eigen::Vector3f(NAN, 0, 1)), -1);
  EXPECT_TRUE(find_correspondences(m, Eigen::Isometry3d::Identity(), index).empty());
}

TEST(Correspondence, ShiftedGridPairsWithItsTwin) {
  const ViewMesh target = grid(20, 20, 0.01f, 1.0f);
  const ViewMesh source = grid(20, 20, 0.01f, 1.0f);
  const MeshPointIndex index(target, Eigen::Isometry3d::Identity());
  Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
  shift.translation() = Eigen::Vector3d(0.002, 0.001, 0.004);
  CorrespondenceOptions options;
  const auto pairs = find_correspondences(source, shift, index, options);
  // Interior targets only: the 18 x 18 inner vertices are reached by exactly their twins.
  ASSERT_EQ(pairs.size(), 18u * 18u);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    EXPECT_EQ(pairs[k].source, pairs[k].target);
    EXPECT_NEAR(pairs[k].distance, std::sqrt(0.002 * 0.002 + 0.001 * 0.001 + 0.004 * 0.004), 1e-5);
    if (k > 0) {
      EXPECT_LT(pairs[k - 1].source, pairs[k].source);
    }
  }
  options.reject_boundary = false;
  EXPECT_EQ(find_correspondences(source, shift, index, options).size(), 400u);
  options.max_distance = 0.004f;
  EXPECT_TRUE(find_correspondences(source, shift, index, options).empty());
}

TEST(Correspondence, RejectsTiltedNormalsAndHair) {
  const ViewMesh target = grid(10, 10, 0.01f, 1.0f);
  ViewMesh source = grid(10, 10, 0.01f, 1.0f);
  const MeshPointIndex index(target, Eigen::Isometry3d::Identity());
  CorrespondenceOptions options;
  options.reject_boundary = false;
  // Tilt the first half of the source normals by 0.8 rad.
  for (std::size_t i = 0; i < 50; ++i)
    source.normals[i] = Eigen::Vector3f(std::sin(0.8f), 0, -std::cos(0.8f));
  options.max_normal_angle = 0.5f;
  EXPECT_EQ(find_correspondences(source, Eigen::Isometry3d::Identity(), index, options).size(),
            50u);
  options.max_normal_angle = 1.0f;
  EXPECT_EQ(find_correspondences(source, Eigen::Isometry3d::Identity(), index, options).size(),
            100u);

  source.hair[3] = 1;
  ViewMesh target_hair = target;
  target_hair.hair[7] = target_hair.hair[8] = 1;
  const MeshPointIndex hair_index(target_hair, Eigen::Isometry3d::Identity());
  options.skip_hair_source = true;
  auto pairs = find_correspondences(source, Eigen::Isometry3d::Identity(), hair_index, options);
  EXPECT_EQ(pairs.size(), 99u);
  options.skip_hair_target = true;
  pairs = find_correspondences(source, Eigen::Isometry3d::Identity(), hair_index, options);
  EXPECT_EQ(pairs.size(), 97u);
  for (const auto& c : pairs) {
    EXPECT_NE(c.source, 3);
    EXPECT_NE(c.target, 7);
    EXPECT_NE(c.target, 8);
  }
}

TEST(Correspondence, SameResultForAnyThreadCount) {
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.003f);
  const ViewMesh target = grid(120, 100, 0.004f, 1.0f);
  ViewMesh source = grid(120, 100, 0.004f, 1.0f);
  for (auto& p : source.points) p += Eigen::Vector3f(noise(rng), noise(rng), noise(rng));
  const MeshPointIndex index(target, Eigen::Isometry3d::Identity());
  std::vector<ss::scan::Correspondence> one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = find_correspondences(source, Eigen::Isometry3d::Identity(), index);
  }
  two = find_correspondences(source, Eigen::Isometry3d::Identity(), index);
  ASSERT_EQ(one.size(), two.size());
  ASSERT_GT(one.size(), 10000u);
  for (std::size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].source, two[k].source);
    EXPECT_EQ(one[k].target, two[k].target);
    EXPECT_EQ(one[k].distance, two[k].distance);
  }
}

TEST(Correspondence, MismatchedArraysAreRejected) {
  ViewMesh bad = grid(3, 3, 0.01f, 1.0f);
  bad.normals.pop_back();
  EXPECT_THROW(MeshPointIndex(bad, Eigen::Isometry3d::Identity()), std::invalid_argument);
  ViewMesh bad_triangle = grid(3, 3, 0.01f, 1.0f);
  bad_triangle.triangles[0][1] = 9;
  EXPECT_THROW(MeshPointIndex(bad_triangle, Eigen::Isometry3d::Identity()), std::invalid_argument);
  const ViewMesh good = grid(3, 3, 0.01f, 1.0f);
  const MeshPointIndex index(good, Eigen::Isometry3d::Identity());
  EXPECT_THROW(find_correspondences(bad, Eigen::Isometry3d::Identity(), index),
               std::invalid_argument);
  CorrespondenceOptions options;
  options.max_distance = NAN;
  EXPECT_THROW(find_correspondences(good, Eigen::Isometry3d::Identity(), index, options),
               std::invalid_argument);
}

}  // namespace
