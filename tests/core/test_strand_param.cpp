// Strand parametrisation (seed 000 eq. 2): offsets in root frames, points by cumulative sum,
// the chain rule back to the offsets.
#include "core/fit/strand_param.hpp"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <cmath>
#include <random>

namespace ss::fit {
namespace {

Eigen::Matrix3d rotation(double a, double b) {
  return (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(b, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

StrandSetData wavy_strands(int S, int n) {
  std::vector<std::vector<Eigen::Vector3f>> lines(S);
  for (int s = 0; s < S; ++s)
    for (int i = 0; i < n; ++i) {
      const float t = 0.01f * i;
      lines[s].push_back(Eigen::Vector3f(0.02f * s + 0.003f * std::sin(40 * t), -t, 0.01f * s));
    }
  return StrandSetData::from_polylines(lines);
}

TEST(StrandParam, PointsAreRootPlusCumulativeOffsetsInTheFrame) {
  StrandParam p;
  p.points = 4;
  p.roots.resize(1, 3);
  p.roots << 1, 2, 3;
  p.frames = {rotation(0.3, -0.7)};
  p.offsets.resize(3, 3);
  p.offsets << 1, 0, 0, 0, 1, 0, 0, 0, 2;
  Points x;
  param_points(p, &x);
  ASSERT_EQ(x.rows(), 4);
  EXPECT_NEAR((x.row(0) - p.roots.row(0)).norm(), 0, 1e-15);
  const Eigen::Vector3d expected =
      p.roots.row(0).transpose() + p.frames[0] * Eigen::Vector3d(1, 1, 2);
  EXPECT_NEAR((x.row(3).transpose() - expected).norm(), 0, 1e-12);
  EXPECT_NEAR((x.row(2) - x.row(1)).norm(), 1.0, 1e-12);
}

TEST(StrandParam, RoundTripThroughStrands) {
  const StrandSetData strands = wavy_strands(3, 100);
  std::vector<Eigen::Matrix3d> frames = {rotation(0.1, 0.2), rotation(1, -1), rotation(2, 0.5)};
  const StrandParam p = param_from_strands(strands, frames, 100);
  EXPECT_EQ(p.strand_count(), 3u);
  EXPECT_EQ(p.offsets.rows(), 3 * 99);
  const StrandSetData back = param_to_strands(p);
  // Equal point counts and uniform spacing: resampling reproduces the points closely.
  EXPECT_LT((back.positions - strands.positions).cwiseAbs().maxCoeff(), 2e-4f);
  // Local offsets are frame-independent: rotating the frame leaves them unchanged in length.
  EXPECT_NEAR(mean_segment_length(p), 0.01, 2e-3);
}

TEST(StrandParam, ResamplesToTheRequestedCount) {
  const StrandSetData strands = wavy_strands(2, 17);
  const StrandParam p =
      param_from_strands(strands, {Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()}, 100);
  const StrandSetData back = param_to_strands(p);
  EXPECT_EQ(back.strand_size(0), 100u);
  EXPECT_EQ(back.positions.row(99), strands.positions.row(16));
  EXPECT_EQ(back.positions.row(100), strands.positions.row(17));
}

TEST(StrandParam, OffsetGradientMatchesFiniteDifferences) {
  const StrandSetData strands = wavy_strands(2, 10);
  StrandParam p = param_from_strands(strands, {rotation(0.4, 0.1), rotation(-1, 2)}, 10);
  // E = sum_l w_l . p_l with a fixed random w, so dE/dp = w.
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  Points w(20, 3);
  for (Eigen::Index i = 0; i < w.size(); ++i) w.data()[i] = normal(rng);
  const auto energy = [&](const StrandParam& q) {
    Points x;
    param_points(q, &x);
    return (x.array() * w.array()).sum();
  };
  Points g;
  param_offset_gradient(p, w, &g);
  for (Eigen::Index i = 0; i < p.offsets.size(); ++i) {
    StrandParam a = p, b = p;
    a.offsets.data()[i] += 1e-6;
    b.offsets.data()[i] -= 1e-6;
    EXPECT_NEAR((energy(a) - energy(b)) / 2e-6, g.data()[i], 1e-6) << i;
  }
}

TEST(StrandParam, RejectsBadInput) {
  const StrandSetData strands = wavy_strands(2, 10);
  EXPECT_THROW(param_from_strands(strands, {Eigen::Matrix3d::Identity()}, 10),
               std::invalid_argument);
  EXPECT_THROW(
      param_from_strands(strands, {Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()}, 1),
      std::invalid_argument);
  StrandSetData flat = StrandSetData::uniform(1, 5);
  EXPECT_THROW(param_from_strands(flat, {Eigen::Matrix3d::Identity()}, 5), std::invalid_argument);
  StrandSetData nan = wavy_strands(1, 5);
  nan.positions(2, 1) = NAN;
  EXPECT_THROW(param_from_strands(nan, {Eigen::Matrix3d::Identity()}, 5), std::invalid_argument);
}

}  // namespace
}  // namespace ss::fit
