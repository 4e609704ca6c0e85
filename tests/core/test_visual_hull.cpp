// Visual hull: the cameras' look box, a sphere carved from its exact silhouettes, bad input.
#include "core/capture/visual_hull.hpp"

#include "core/synthetic/synth_capture.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace ss {
namespace {

const Eigen::Vector3d kCentre(0.02, 0.1, -0.03);
constexpr double kRadius = 0.1;

// The silhouette of the sphere: pixels whose centre ray meets it.
SilhouetteView sphere_view(const Camera& cam) {
  SilhouetteView v{cam,
                   std::vector<std::uint8_t>(static_cast<std::size_t>(cam.width) * cam.height)};
  const Eigen::Vector3d o = cam.center();
  const Eigen::Matrix3d rt = cam.rotation.conjugate().toRotationMatrix();
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Eigen::Vector3d d =
          (rt * Eigen::Vector3d((x + 0.5 - cam.cx) / cam.fx, (y + 0.5 - cam.cy) / cam.fy, 1))
              .normalized();
      const Eigen::Vector3d oc = kCentre - o;
      const double along = oc.dot(d);
      v.mask[static_cast<std::size_t>(y) * cam.width + x] =
          (oc - along * d).norm() < kRadius ? 255 : 0;
    }
  return v;
}

std::vector<SilhouetteView> sphere_views(int count) {
  const CameraRigData rig =
      synthetic::make_capture_cameras(count, 160, 120, kCentre, 2 * kRadius, 0.7, 0.7, -0.6);
  std::vector<SilhouetteView> views;
  for (const Camera& c : rig.cameras) views.push_back(sphere_view(c));
  return views;
}

TEST(VisualHull, LookBoxIsCentredWhereTheCamerasLook) {
  const std::vector<SilhouetteView> views = sphere_views(12);
  std::vector<Camera> cameras;
  for (const SilhouetteView& v : views) cameras.push_back(v.camera);
  const HullBox box = camera_look_box(cameras);
  EXPECT_LT(((0.5f * (box.lo + box.hi)).cast<double>() - kCentre).norm(), 1e-3);
  EXPECT_GT((box.hi - box.lo).minCoeff(), 2 * kRadius);
}

TEST(VisualHull, CarvedSphereEnclosesTheSphereTightly) {
  const std::vector<SilhouetteView> views = sphere_views(16);
  HullBox box;
  box.lo = (kCentre.array() - 0.2).cast<float>();
  box.hi = (kCentre.array() + 0.2).cast<float>();
  VisualHullOptions options;
  options.resolution = 100;
  const VisualHull hull = carve_visual_hull(views, box, options);
  const float cell = hull.field.spacing;
  ASSERT_GT(hull.surface.mesh.n_vertices(), 1000u);
  double mean = 0;
  for (const auto v : hull.surface.mesh.vertices()) {
    const auto& p = hull.surface.mesh.point(v);
    const double r = (Eigen::Vector3d(p[0], p[1], p[2]) - kCentre).norm();
    EXPECT_GT(r, kRadius - 1.5 * cell);
    mean += r;
  }
  mean /= static_cast<double>(hull.surface.mesh.n_vertices());
  EXPECT_LT(mean, kRadius * 1.06);
  EXPECT_LT(hull.field.sample(kCentre.cast<float>()), -0.09f);
}

TEST(VisualHull, BadInputIsRejected) {
  std::vector<SilhouetteView> views = sphere_views(4);
  HullBox box;
  box.lo = Eigen::Vector3f::Constant(-0.3f);
  box.hi = Eigen::Vector3f::Constant(0.3f);
  EXPECT_THROW(carve_visual_hull({}, box), std::invalid_argument);
  std::vector<SilhouetteView> empty = views;
  for (SilhouetteView& v : empty) std::fill(v.mask.begin(), v.mask.end(), 0);
  EXPECT_THROW(carve_visual_hull(empty, box), std::invalid_argument);
  std::vector<SilhouetteView> wrong = views;
  wrong[1].mask.resize(10);
  EXPECT_THROW(carve_visual_hull(wrong, box), std::invalid_argument);
  EXPECT_THROW(camera_look_box({views[0].camera}), std::invalid_argument);
}

}  // namespace
}  // namespace ss
