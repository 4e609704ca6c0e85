// Similarity ICP: a known rotation, translation and scale recovered; partial overlap trimmed.
#include "core/geom/similarity_icp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ss::geom {
namespace {

// Points on a bumped ellipsoid, deterministic.
std::vector<Eigen::Vector3f> ellipsoid_points(int n) {
  std::mt19937 rng(7);
  std::normal_distribution<float> g;
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3f d(g(rng), g(rng), g(rng));
    d.normalize();
    // An ellipsoid with a bump off its axes, so that no rotation maps it onto itself.
    const Eigen::Vector3f bump_axis = Eigen::Vector3f(0.5f, 0.3f, 1).normalized();
    const float bump = 0.04f * std::exp(-(d - bump_axis).squaredNorm() / 0.15f);
    points.push_back(d.cwiseProduct(Eigen::Vector3f(0.08f, 0.11f, 0.1f)) + bump * d);
  }
  return points;
}

TEST(SimilarityIcp, RecoversAKnownSimilarity) {
  const std::vector<Eigen::Vector3f> target = ellipsoid_points(6000);
  const Eigen::Affine3d truth = Eigen::Translation3d(0.01, -0.02, 0.015) *
                                Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.3, 1, 0.1).normalized()) *
                                Eigen::Scaling(1.08);
  std::vector<Eigen::Vector3f> source;
  const Eigen::Affine3f inverse = truth.inverse().cast<float>();
  for (int i = 0; i < 3000; ++i) source.push_back(inverse * target[2 * i]);
  SimilarityIcpOptions options;
  options.trim_fraction = 1.0f;
  const SimilarityIcpResult r =
      similarity_icp(source, target, Eigen::Affine3d::Identity(), options);
  EXPECT_NEAR(r.scale, 1.08, 2e-3);
  EXPECT_LT((r.transform.matrix() - truth.matrix()).norm(), 5e-3);
  EXPECT_LT(r.rms, 2e-3);
  EXPECT_EQ(r.pairs, 3000);
}

TEST(SimilarityIcp, RigidModeKeepsTheScaleAndTrimsWhatTheTargetLacks) {
  std::vector<Eigen::Vector3f> target = ellipsoid_points(6000);
  std::vector<Eigen::Vector3f> source;
  for (const Eigen::Vector3f& p : target) source.push_back(p + Eigen::Vector3f(0.004f, 0, 0));
  // The target lacks its lower part: those source points pair badly and are trimmed.
  std::erase_if(target, [](const Eigen::Vector3f& p) { return p.y() < -0.06f; });
  SimilarityIcpOptions options;
  options.scale = false;
  const SimilarityIcpResult r =
      similarity_icp(source, target, Eigen::Affine3d::Identity(), options);
  EXPECT_DOUBLE_EQ(std::round(r.scale * 1e6) / 1e6, 1.0);
  EXPECT_NEAR(r.transform.translation().x(), -0.004, 1e-3);
  EXPECT_TRUE(r.converged);
}

TEST(SimilarityIcp, BadInputIsRejected) {
  const std::vector<Eigen::Vector3f> points = ellipsoid_points(100);
  EXPECT_THROW(similarity_icp({}, points, Eigen::Affine3d::Identity()), std::invalid_argument);
  std::vector<Eigen::Vector3f> nan = points;
  nan[3].x() = NAN;
  EXPECT_THROW(similarity_icp(nan, points, Eigen::Affine3d::Identity()), std::invalid_argument);
  SimilarityIcpOptions bad;
  bad.trim_fraction = 0;
  EXPECT_THROW(similarity_icp(points, points, Eigen::Affine3d::Identity(), bad),
               std::invalid_argument);
}

}  // namespace
}  // namespace ss::geom
