#include <gtest/gtest.h>

#include <cmath>

#include "render/view_camera.hpp"

namespace ss {
namespace {

TEST(ViewCamera, CentreRayPointsAtOrbitTarget) {
  OrbitCamera orbit;
  orbit.target = {0.1f, 0.2f, -0.3f};
  orbit.azimuth = 0.7f;
  orbit.elevation = 0.3f;
  orbit.distance = 2.f;
  const ViewCamera v = orbit.view(640, 480);
  const Ray ray = v.pick_ray(320.f, 240.f);
  const Eigen::Vector3f to_target = (orbit.target - ray.origin).normalized();
  EXPECT_NEAR(ray.direction.dot(to_target), 1.f, 1e-5f);
  EXPECT_NEAR((ray.origin - orbit.eye()).norm(), 0.f, 1e-5f);
}

TEST(ViewCamera, ProjectInvertsPickRay) {
  OrbitCamera orbit;
  orbit.azimuth = -1.1f;
  orbit.elevation = 0.5f;
  orbit.distance = 1.5f;
  const ViewCamera v = orbit.view(800, 600);
  for (float px : {10.f, 400.f, 777.f})
    for (float py : {5.f, 300.f, 590.f}) {
      const Ray ray = v.pick_ray(px, py);
      const Eigen::Vector3f p = ray.origin + 1.3f * ray.direction;
      const Eigen::Vector3f s = v.project(p);
      EXPECT_NEAR(s.x(), px, 1e-2f);
      EXPECT_NEAR(s.y(), py, 1e-2f);
    }
}

TEST(ViewCamera, FrameFitsBoundingSphere) {
  Bounds b;
  b.extend(Eigen::Vector3f(-0.1f, -0.5f, -0.1f));
  b.extend(Eigen::Vector3f(0.1f, 0.2f, 0.1f));
  OrbitCamera orbit;
  orbit.frame(b);
  EXPECT_TRUE(orbit.target.isApprox(b.center()));
  // The sphere subtends no more than the vertical field of view.
  EXPECT_LE(std::asin(b.radius() / orbit.distance) * 2.f, orbit.fov_y + 1e-5f);
}

TEST(ViewCamera, RigCameraViewMatchesColmapProjection) {
  Camera cam;
  cam.width = 640;
  cam.height = 480;
  cam.fx = 500;
  cam.fy = 520;
  cam.cx = 300;
  cam.cy = 250;
  cam.rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1, 0.1).normalized()));
  cam.translation = {0.05, -0.1, 1.2};
  // Same size: pixel coordinates must agree exactly with the COLMAP projection.
  const ViewCamera v = view_from_camera(cam, 640, 480, 0.01f, 10.f);
  for (const Eigen::Vector3d& w : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, -0.05, 0.2),
                                   Eigen::Vector3d(-0.2, 0.1, -0.1)}) {
    const Eigen::Vector2d expected = cam.project(w);
    const Eigen::Vector3f got = v.project(w.cast<float>());
    EXPECT_NEAR(got.x(), expected.x(), 1e-2);
    EXPECT_NEAR(got.y(), expected.y(), 1e-2);
  }
  EXPECT_TRUE(v.eye.isApprox(cam.center().cast<float>(), 1e-5f));
  // Letterboxed into a wider target: scaled by the height ratio and centred horizontally.
  const ViewCamera wide = view_from_camera(cam, 1280, 480, 0.01f, 10.f);
  const Eigen::Vector2d e = cam.project({0.1, -0.05, 0.2});
  const Eigen::Vector3f g = wide.project(Eigen::Vector3f(0.1f, -0.05f, 0.2f));
  EXPECT_NEAR(g.x(), e.x() + 320.0, 1e-2);
  EXPECT_NEAR(g.y(), e.y(), 1e-2);
}

TEST(ViewCamera, ZoomAndOrbitStayInRange) {
  OrbitCamera orbit;
  for (int i = 0; i < 1000; ++i) orbit.zoom(5.f);
  EXPECT_GT(orbit.distance, 0.f);
  for (int i = 0; i < 1000; ++i) orbit.orbit(0.f, 100.f);
  EXPECT_LT(orbit.elevation, 1.5708f);
  EXPECT_TRUE(orbit.view(100, 100).view.allFinite());
}

}  // namespace
}  // namespace ss
