#include "core/scan/depth_mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace {

using ss::scan::DepthMeshOptions;
using ss::scan::TofFrame;
using ss::scan::TofIntrinsics;
using ss::scan::ViewMesh;

TofIntrinsics camera(int w = 40, int h = 30) {
  TofIntrinsics k;
  k.width = w;
  k.height = h;
  k.fx = k.fy = 220;
  k.cx = w / 2.0;
  k.cy = h / 2.0;
  return k;
}

// Depth of the plane n . x = d along each pixel ray.
std::vector<float> plane_depth(const TofIntrinsics& k, const Eigen::Vector3d& n, double d) {
  std::vector<float> z(std::size_t(k.width) * k.height);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d ray((u + 0.5 - k.cx) / k.fx, (v + 0.5 - k.cy) / k.fy, 1);
      z[std::size_t(v) * k.width + u] = float(d / n.dot(ray));
    }
  return z;
}

void expect_oriented(const ViewMesh& m) {
  for (const auto& t : m.triangles) {
    const Eigen::Vector3f a = m.points[t[0]], b = m.points[t[1]], c = m.points[t[2]];
    const Eigen::Vector3f n = (b - a).cross(c - a);
    EXPECT_GT(n.dot(-(a + b + c) / 3), 0) << "triangle not counter-clockwise from the camera";
  }
  for (std::size_t i = 0; i < m.size(); ++i) {
    EXPECT_NEAR(m.normals[i].norm(), 1.0f, 1e-5f);
    EXPECT_LT(m.normals[i].dot(m.points[i]), 0) << "normal away from the camera";
  }
}

TEST(DepthMesh, BackProjectThroughPixelCentre) {
  const TofIntrinsics k = camera();
  const Eigen::Vector3f p = ss::scan::back_project(k, 20, 15, 2.0f);
  EXPECT_NEAR(p.x(), 0.5 / 220 * 2, 1e-7);
  EXPECT_NEAR(p.y(), 0.5 / 220 * 2, 1e-7);
  EXPECT_EQ(p.z(), 2.0f);
}

TEST(DepthMesh, FrontalPlaneIsFullyTriangulatedAndOriented) {
  const TofIntrinsics k = camera();
  const auto z = plane_depth(k, Eigen::Vector3d(0.1, -0.2, 1).normalized(), 1.0);
  const ViewMesh m = ss::scan::triangulate_depth(k, z, {}, {});
  EXPECT_EQ(m.size(), std::size_t(k.width * k.height));
  EXPECT_EQ(m.triangles.size(), std::size_t(2 * (k.width - 1) * (k.height - 1)));
  expect_oriented(m);
  const Eigen::Vector3f expected = -Eigen::Vector3f(0.1f, -0.2f, 1).normalized();
  for (const auto& n : m.normals) EXPECT_GT(n.dot(expected), 0.9999f);
  for (std::size_t i = 0; i < m.size(); ++i) {
    const int u = m.pixel[i] % k.width, v = m.pixel[i] / k.width;
    EXPECT_LT((m.points[i] - ss::scan::back_project(k, u, v, z[m.pixel[i]])).norm(), 1e-6f);
  }
}

TEST(DepthMesh, DepthJumpFacesAreRejected) {
  const TofIntrinsics k = camera();
  std::vector<float> z(std::size_t(k.width) * k.height);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) z[std::size_t(v) * k.width + u] = u < 20 ? 1.0f : 1.3f;
  const ViewMesh m = ss::scan::triangulate_depth(k, z, {}, {});
  // Both halves stay, the column of quads over the jump goes.
  EXPECT_EQ(m.size(), std::size_t(k.width * k.height));
  EXPECT_EQ(m.triangles.size(), std::size_t(2 * (k.width - 2) * (k.height - 1)));
  for (const auto& t : m.triangles) {
    const float za = m.points[t[0]].z();
    for (int c : t) EXPECT_EQ(m.points[c].z(), za);
  }
  expect_oriented(m);
}

TEST(DepthMesh, GrazingFacesAreRejected) {
  const TofIntrinsics k = camera();
  DepthMeshOptions options;
  options.max_edge_over_depth = 1.0f;  // test the angle alone
  options.max_view_angle = 1.2f;       // about 69 degrees
  // Seen at about 60 degrees: kept; at about 80 degrees: rejected.
  const double a60 = 60 * M_PI / 180, a80 = 80 * M_PI / 180;
  const auto z60 = plane_depth(k, Eigen::Vector3d(std::sin(a60), 0, std::cos(a60)), 1.0);
  const auto z80 = plane_depth(k, Eigen::Vector3d(std::sin(a80), 0, std::cos(a80)), 0.3);
  EXPECT_EQ(ss::scan::triangulate_depth(k, z60, {}, {}, options).triangles.size(),
            std::size_t(2 * (k.width - 1) * (k.height - 1)));
  const ViewMesh m80 = ss::scan::triangulate_depth(k, z80, {}, {}, options);
  EXPECT_TRUE(m80.triangles.empty());
  EXPECT_TRUE(m80.points.empty());
}

TEST(DepthMesh, UnreferencedVerticesAreRemoved) {
  const TofIntrinsics k = camera(10, 8);
  std::vector<float> z(80, 0.0f);
  // A 3x3 block of valid pixels and one isolated valid pixel, and an L of three.
  for (int v = 1; v <= 3; ++v)
    for (int u = 1; u <= 3; ++u) z[v * 10 + u] = 1.0f;
  z[6 * 10 + 8] = 1.0f;
  z[5 * 10 + 5] = z[5 * 10 + 6] = z[6 * 10 + 5] = 1.0f;
  const ViewMesh m = ss::scan::triangulate_depth(k, z, {}, {});
  EXPECT_EQ(m.size(), 9u);
  EXPECT_EQ(m.triangles.size(), 8u);
  std::vector<int> used(m.size(), 0);
  for (const auto& t : m.triangles)
    for (int c : t) used[c] = 1;
  for (int u : used) EXPECT_EQ(u, 1);
  for (int p : m.pixel) {
    const int u = p % 10, v = p / 10;
    EXPECT_TRUE(u >= 1 && u <= 3 && v >= 1 && v <= 3) << p;
  }
}

TEST(DepthMesh, ForegroundUsesDepthAndAmplitudeThresholds) {
  const TofIntrinsics k = camera(4, 1);
  TofFrame f;
  f.depth_m = {1.0f, 3.0f, 1.0f, NAN};
  f.amplitude = {0.5f, 0.5f, 0.01f, 0.5f};
  const auto mask = ss::scan::foreground_mask(k, f);
  EXPECT_EQ(mask, (std::vector<std::uint8_t>{1, 0, 0, 0}));
}

TEST(DepthMesh, FrameMeshCarriesAmplitude) {
  const TofIntrinsics k = camera(12, 10);
  TofFrame f;
  f.depth_m = plane_depth(k, Eigen::Vector3d(0, 0, 1), 1.2);
  f.amplitude.assign(120, 0.6f);
  f.depth_m[0] = 0;  // no return: the corner quad goes, its other three pixels stay
  const ViewMesh m = ss::scan::depth_mesh(k, f);
  EXPECT_EQ(m.size(), 119u);
  EXPECT_EQ(m.triangles.size(), std::size_t(2 * 11 * 9 - 2));
  for (float a : m.amplitude) EXPECT_EQ(a, 0.6f);
  for (float v : m.depth_variance) EXPECT_EQ(v, 0.0f);
  expect_oriented(m);
}

TEST(DepthMesh, BadInputIsRejected) {
  TofIntrinsics k = camera(4, 4);
  TofFrame f;
  f.depth_m.assign(15, 1.0f);
  f.amplitude.assign(16, 1.0f);
  try {
    ss::scan::depth_mesh(k, f);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("15"), std::string::npos) << e.what();
  }
  k.fx = 0;
  f.depth_m.assign(16, 1.0f);
  EXPECT_THROW(ss::scan::depth_mesh(k, f), std::invalid_argument);
}

}  // namespace
