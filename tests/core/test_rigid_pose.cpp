// Tests of rigid poses: the component-wise transform agrees with the matrix product, inverses,
// and sampling of a track between and beyond its frames.
#include "core/anim/rigid_pose.hpp"

#include <gtest/gtest.h>

namespace ss::anim {
namespace {

TEST(RigidPose, TransformInverseAndSampling) {
  RigidPose p;
  p.rotation =
      Eigen::Quaternionf(Eigen::AngleAxisf(1.1f, Eigen::Vector3f(0.3f, -1, 0.2f).normalized()));
  p.translation = Eigen::Vector3f(0.5f, -0.25f, 2);
  const Eigen::Vector3f x(0.1f, 0.7f, -0.3f);
  EXPECT_LT((p.apply(x) - (p.matrix() * x + p.translation)).norm(), 1e-6f);
  EXPECT_LT((p.inverse().apply(p.apply(x)) - x).norm(), 1e-6f);

  PoseTrackData t;
  t.frames_per_second = 10;
  t.rotations = {Eigen::Quaternionf::Identity(), p.rotation};
  t.translations = {Eigen::Vector3f::Zero(), p.translation};
  const RigidPose mid = sample_pose(t, 0.5);
  EXPECT_NEAR(rotation_angle_between(mid, RigidPose{}), 0.55f, 1e-5f);
  EXPECT_LT((mid.translation - 0.5f * p.translation).norm(), 1e-6f);
  EXPECT_LT(rotation_angle_between(sample_pose_at_time(t, 0.05), mid), 1e-6f);
  EXPECT_EQ(sample_pose(t, 7).translation, p.translation);
  EXPECT_EQ(sample_pose(t, std::nan("")).translation, Eigen::Vector3f::Zero());
  EXPECT_EQ(sample_pose(t, 1).rotation.coeffs(), p.rotation.coeffs());
}

}  // namespace
}  // namespace ss::anim
