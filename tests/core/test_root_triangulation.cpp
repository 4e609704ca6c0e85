// Tests of the Delaunay triangulation of guide roots and point location: empty circumcircles,
// the whole convex hull covered, barycentric weights, duplicates and degenerate input.
#include "core/groom/root_triangulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ss::groom {
namespace {

using Vec2 = Eigen::Vector2d;

double area(const Triangulation2& t) {
  double a = 0;
  for (const auto& tr : t.triangles) {
    const Vec2 &p = t.points[tr[0]], &q = t.points[tr[1]], &r = t.points[tr[2]];
    a += 0.5 * ((q - p).x() * (r - p).y() - (q - p).y() * (r - p).x());
  }
  return a;
}

TEST(RootTriangulation, DelaunayAndLocate) {
  std::mt19937 gen(4);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec2> pts = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};  // the hull is the unit square
  for (int i = 0; i < 300; ++i) pts.emplace_back(u(gen), u(gen));
  const Triangulation2 t = delaunay_triangulation(pts);
  ASSERT_FALSE(t.triangles.empty());
  EXPECT_NEAR(area(t), 1.0, 1e-9);
  EXPECT_EQ(t.triangles.size(), 2 * pts.size() - 2 - 4);  // 2n - 2 - hull points
  for (const auto& tr : t.triangles) {
    const Vec2 &a = t.points[tr[0]], &b = t.points[tr[1]], &c = t.points[tr[2]];
    // Circumcentre and radius; no other point strictly inside.
    const double d =
        2 * (a.x() * (b.y() - c.y()) + b.x() * (c.y() - a.y()) + c.x() * (a.y() - b.y()));
    const Vec2 o((a.squaredNorm() * (b.y() - c.y()) + b.squaredNorm() * (c.y() - a.y()) +
                  c.squaredNorm() * (a.y() - b.y())) /
                     d,
                 (a.squaredNorm() * (c.x() - b.x()) + b.squaredNorm() * (a.x() - c.x()) +
                  c.squaredNorm() * (b.x() - a.x())) /
                     d);
    const double r = (a - o).norm();
    for (const Vec2& p : pts) ASSERT_GE((p - o).norm(), r * (1 - 1e-9));
  }
  for (int i = 0; i < 500; ++i) {
    const Vec2 q(u(gen), u(gen));
    Eigen::Vector3d w;
    const int at = locate_triangle(t, q, i % static_cast<int>(t.triangles.size()), &w);
    ASSERT_GE(at, 0);
    ASSERT_GE(w.minCoeff(), -1e-12);
    ASSERT_NEAR(w.sum(), 1.0, 1e-12);
    const auto& tr = t.triangles[at];
    const Vec2 back = w[0] * t.points[tr[0]] + w[1] * t.points[tr[1]] + w[2] * t.points[tr[2]];
    ASSERT_LT((back - q).norm(), 1e-12);
  }
  EXPECT_EQ(locate_triangle(t, Vec2(1.5, 0.5), 0, nullptr), -1);
  EXPECT_EQ(locate_triangle(t, Vec2(NAN, 0.5), 0, nullptr), -1);
}

TEST(RootTriangulation, DuplicatesAndDegenerateInput) {
  const Triangulation2 dup = delaunay_triangulation({{0, 0}, {1, 0}, {0, 1}, {1, 0}});
  EXPECT_EQ(dup.triangles.size(), 1u);
  EXPECT_EQ(dup.vertex_triangle[3], -1);
  EXPECT_TRUE(delaunay_triangulation({{0, 0}, {1, 1}, {2, 2}}).triangles.empty());
  EXPECT_TRUE(delaunay_triangulation({{0, 0}, {1, 1}}).triangles.empty());
  EXPECT_TRUE(delaunay_triangulation({{0, 0}, {1, NAN}, {0, 1}}).triangles.empty());
  EXPECT_EQ(locate_triangle(Triangulation2{}, Vec2(0, 0), 0, nullptr), -1);
}

}  // namespace
}  // namespace ss::groom
