#include "core/scan/hair_region.hpp"
#include "core/scan/icp.hpp"
#include "core/scan/temporal_average.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/scan_synthetic.hpp"

namespace {

using ss::scan::ViewMesh;

double angle_of(const Eigen::Matrix3d& r) {
  return Eigen::AngleAxisd(r).angle();
}

// Pose error at the body: rotation angle, and the largest displacement over the mesh.
void pose_error(const ViewMesh& m, const Eigen::Isometry3d& got, const Eigen::Isometry3d& truth,
                double* degrees, double* metres) {
  *degrees = angle_of((got.linear() * truth.linear().transpose())) * 180 / M_PI;
  *metres = 0;
  for (const auto& p : m.points)
    *metres = std::max(*metres, (got * p.cast<double>() - truth * p.cast<double>()).norm());
}

ViewMesh averaged(double angle, unsigned seed) {
  const auto k = ss::test::sr4000();
  const auto truth = ss::test::render_truth(ss::test::default_body(), k, angle);
  ViewMesh m = ss::scan::average_view_mesh(ss::test::make_view(truth, k, 30, seed));
  ss::scan::label_hair_region(m);
  return m;
}

TEST(Icp, RecoversKnownRigidTransformFromNoisyData) {
  const ViewMesh target = averaged(0.0, 1);
  const ViewMesh source = averaged(0.0, 2);  // same view, independent noise
  const ss::scan::MeshPointIndex index(target, Eigen::Isometry3d::Identity());
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();  // source camera to target camera
  // The source was taken by a camera moved by `offset`; ICP starts from identity.
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.rotate(Eigen::AngleAxisd(4 * M_PI / 180, Eigen::Vector3d(0.2, 1, 0.1).normalized()));
  offset.pretranslate(Eigen::Vector3d(0.015, -0.01, 0.02));
  ViewMesh moved = source;
  for (std::size_t i = 0; i < moved.size(); ++i) {
    moved.points[i] = (offset.inverse() * source.points[i].cast<double>()).cast<float>();
    moved.normals[i] =
        (offset.linear().transpose() * source.normals[i].cast<double>()).cast<float>();
  }
  truth = offset;
  ss::scan::IcpOptions options;
  options.correspondence.skip_hair_source = options.correspondence.skip_hair_target = true;
  options.correspondence.max_distance = 0.06f;
  const auto result =
      ss::scan::icp_point_to_plane(moved, Eigen::Isometry3d::Identity(), index, options);
  double deg = 0, m = 0;
  pose_error(moved, result.source_to_common, truth, &deg, &m);
  EXPECT_TRUE(result.converged);
  EXPECT_GT(result.pairs, 2000);
  EXPECT_LT(result.rms, 0.003);
  EXPECT_LT(deg, 0.3);
  EXPECT_LT(m, 0.002);
  std::printf("same view: %.4f deg, %.2f mm, rms %.2f mm, %d pairs, %d iterations\n", deg, m * 1e3,
              result.rms * 1e3, result.pairs, result.iterations);
}

TEST(Icp, RegistersATurnedViewFromACoarseGuess) {
  const auto k = ss::test::sr4000();
  const auto body = ss::test::default_body();
  const ViewMesh target = averaged(0.0, 3);
  const ViewMesh source = averaged(M_PI / 4, 4);
  const Eigen::Isometry3d truth = ss::test::render_truth(body, k, M_PI / 4).camera_to_common;
  Eigen::Isometry3d guess = truth;
  guess.prerotate(Eigen::AngleAxisd(5 * M_PI / 180, Eigen::Vector3d::UnitY()));
  guess.pretranslate(Eigen::Vector3d(0.02, 0.01, -0.015));
  const ss::scan::MeshPointIndex index(target, Eigen::Isometry3d::Identity());
  ss::scan::IcpOptions options;
  options.correspondence.skip_hair_source = options.correspondence.skip_hair_target = true;
  options.correspondence.max_distance = 0.08f;
  const auto result = ss::scan::icp_point_to_plane(source, guess, index, options);
  double deg = 0, m = 0;
  pose_error(source, result.source_to_common, truth, &deg, &m);
  std::printf("45 degree turn: %.4f deg, %.2f mm, rms %.2f mm, %d pairs, %d iterations\n", deg,
              m * 1e3, result.rms * 1e3, result.pairs, result.iterations);
  EXPECT_LT(deg, 0.3);
  EXPECT_LT(m, 0.004);
  EXPECT_GT(result.pairs, 500);
}

TEST(Icp, TooFewPairsIsNotConverged) {
  const ViewMesh target = averaged(0.0, 5);
  const ss::scan::MeshPointIndex index(target, Eigen::Isometry3d::Identity());
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(1.0, 0, 0);  // nothing within reach
  const auto result = ss::scan::icp_point_to_plane(target, far, index);
  EXPECT_FALSE(result.converged);
  EXPECT_EQ(result.pairs, 0);
  EXPECT_EQ(result.iterations, 0);
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = NAN;
  EXPECT_THROW(ss::scan::icp_point_to_plane(target, bad, index), std::invalid_argument);
}

}  // namespace
