// Tests of iso-surface extraction: closed oriented manifolds for a sphere, for two spheres and
// for an ambiguous saddle configuration, vertices on the level set, identical output for any
// thread count.
#include "core/geom/iso_surface.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

namespace ss::geom {
namespace {

using Vec3 = Eigen::Vector3f;

template <class F>
ScalarGrid sampled(const Vec3& lo, float h, int n, F f) {
  ScalarGrid g;
  g.allocate(lo, h, n, n, n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        float v = f(g.position(i, j, k));
        if (v == 0) v = 1e-9f;
        g.values[g.index(i, j, k)] = v;
      }
  return g;
}

// Every edge used by exactly two triangles, once in each direction; returns the Euler
// characteristic.
long check_closed(const IsoSurface& s) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : s.triangles)
    for (int a = 0; a < 3; ++a) ++directed[{t[a], t[(a + 1) % 3]}];
  for (const auto& [e, n] : directed) {
    EXPECT_EQ(n, 1);
    EXPECT_EQ(directed.count({e.second, e.first}), 1u);
  }
  return static_cast<long>(s.points.size()) - static_cast<long>(directed.size() / 2) +
         static_cast<long>(s.triangles.size());
}

TEST(IsoSurface, SphereIsClosedOrientedAndOnTheLevelSet) {
  const ScalarGrid g =
      sampled(Vec3::Constant(-1), 0.05f, 41, [](const Vec3& p) { return p.norm() - 0.7f; });
  const IsoSurface s = extract_iso_surface(g);
  ASSERT_GT(s.triangles.size(), 1000u);
  EXPECT_EQ(check_closed(s), 2);
  for (const Vec3& p : s.points) ASSERT_NEAR(p.norm(), 0.7f, 0.01f);
  double volume = 0;
  for (const auto& t : s.triangles)
    volume += s.points[t[0]].cast<double>().dot(
                  s.points[t[1]].cast<double>().cross(s.points[t[2]].cast<double>())) /
              6;
  EXPECT_NEAR(volume, 4.0 / 3.0 * M_PI * 0.343, 0.03);  // outward faces
}

TEST(IsoSurface, NoiseAndSaddlesStayManifold) {
  // Random signs make every ambiguous cube case appear; the table must still close up.
  std::mt19937 gen(9);
  std::uniform_real_distribution<float> u(-1, 1);
  ScalarGrid g;
  g.allocate(Vec3::Zero(), 1.0f, 14, 14, 14);
  for (int k = 0; k < 14; ++k)
    for (int j = 0; j < 14; ++j)
      for (int i = 0; i < 14; ++i) {
        const bool boundary = i == 0 || j == 0 || k == 0 || i == 13 || j == 13 || k == 13;
        float v = boundary ? 1.0f : u(gen);
        if (v == 0) v = 0.5f;
        g.values[g.index(i, j, k)] = v;
      }
  const IsoSurface s = extract_iso_surface(g);
  ASSERT_GT(s.triangles.size(), 100u);
  const long euler = check_closed(s);
  EXPECT_EQ(euler % 2, 0);
  // OpenMesh accepts every triangle: no vertex is a non-manifold fan.
  OpenMesh::TriMesh_ArrayKernelT<> mesh;
  std::vector<OpenMesh::VertexHandle> h;
  for (const Vec3& p : s.points) h.push_back(mesh.add_vertex({p.x(), p.y(), p.z()}));
  for (const auto& t : s.triangles)
    ASSERT_TRUE(mesh.add_face(h[t[0]], h[t[1]], h[t[2]]).is_valid());
  for (const auto v : mesh.vertices()) ASSERT_TRUE(mesh.is_manifold(v));
}

TEST(IsoSurface, IdenticalForAnyThreadCount) {
  const auto field = [](const Vec3& p) {
    return std::min((p - Vec3(0.3f, 0, 0)).norm() - 0.25f, (p + Vec3(0.3f, 0, 0)).norm() - 0.25f);
  };
  const ScalarGrid g = sampled(Vec3::Constant(-0.8f), 0.02f, 81, field);
  const IsoSurface a = extract_iso_surface(g);
  IsoSurface b;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    b = extract_iso_surface(g);
  }
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(check_closed(a), 4);  // two spheres
  EXPECT_THROW(extract_iso_surface(ScalarGrid{}), std::invalid_argument);
}

}  // namespace
}  // namespace ss::geom
