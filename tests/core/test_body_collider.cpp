// Tests of the body's signed distance field: the analytic demo bust sampled on a grid, the same
// bust from its mesh, a reach box that misses the body, points outside the grid, and bad input.
#include "core/dynamics/body_collider.hpp"

#include "core/geom/surface_query.hpp"
#include "core/synthetic/hairstyle.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

namespace ss::dynamics {
namespace {

using Vec3 = Eigen::Vector3f;

const MeshData& head() {
  static const MeshData m = synthetic::make_head_bust();
  return m;
}

TEST(BodyCollider, ReachBoxGrowsTheRootsByTheLongestStrand) {
  const StrandSetData s = StrandSetData::from_polylines(
      {{Vec3(0, 0, 0), Vec3(0, -0.1f, 0), Vec3(0, -0.2f, 0)}, {Vec3(0.1f, 0, 0)}});
  Vec3 lo, hi;
  strand_reach_box(s, &lo, &hi);
  EXPECT_TRUE(lo.isApprox(Vec3(-0.2f, -0.2f, -0.2f)));
  EXPECT_TRUE(hi.isApprox(Vec3(0.3f, 0.2f, 0.2f)));
  EXPECT_THROW(strand_reach_box(StrandSetData{}, &lo, &hi), std::invalid_argument);
}

TEST(BodyCollider, AnalyticShapeOnAGridMatchesTheShapeNearTheSurface) {
  const synthetic::HeadShape shape;
  const BodyCollider c =
      collider_from_shape(shape, Vec3(-0.3f, -0.3f, -0.3f), Vec3(0.3f, 0.3f, 0.3f));
  ASSERT_FALSE(c.empty());
  // The grid is clipped to the body's box plus padding.
  EXPECT_GE(c.distance.origin.y(), shape.box_min().y() - 0.0101f);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1, 1);
  int near = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vec3 p(0.15f * u(rng), 0.15f * u(rng) - 0.05f, 0.15f * u(rng));
    const float exact = shape.distance(p);
    if (std::abs(exact) > 0.01f) continue;
    ++near;
    EXPECT_NEAR(c.signed_distance(p), exact, 1.5e-3f) << p.transpose();
  }
  EXPECT_GT(near, 100);
  Vec3 g;
  EXPECT_TRUE(std::isinf(c.signed_distance(Vec3(2, 0, 0), &g)));
  EXPECT_EQ(g, Vec3::Zero());
  // The gradient points outwards: up at the crown.
  const float top = shape.box_max().y();
  c.signed_distance(Vec3(0, top - 0.004f, 0), &g);
  EXPECT_GT(g.normalized().y(), 0.9f);
}

TEST(BodyCollider, MeshFieldMatchesTheMeshsExactDistance) {
  const synthetic::HeadShape shape;
  const Vec3 lo(-0.12f, -0.05f, -0.14f), hi(0.12f, 0.16f, 0.14f);  // the cranium
  const BodyCollider c = collider_from_mesh(head(), lo, hi);
  ASSERT_FALSE(c.empty());
  const geom::SurfaceQuery query({geom::SurfaceMesh{
      std::shared_ptr<const MeshData>(std::shared_ptr<const MeshData>(), &head())}});
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0, 1);
  int checked = 0, sign_errors = 0;
  float worst = 0;
  for (int k = 0; k < 3000; ++k) {
    const Vec3 p = lo + (hi - lo).cwiseProduct(Vec3(u(rng), u(rng), u(rng)));
    const float exact = query.signed_distance(p);
    const float d = c.signed_distance(p);
    // The analytic shape the mesh was made from agrees on the side, away from the surface.
    if (std::abs(shape.distance(p)) > 4e-3f && (d < 0) != (shape.distance(p) < 0)) ++sign_errors;
    if (std::abs(exact) > 0.01f) continue;
    ++checked;
    // Trilinear interpolation of the exact node values, 4 mm apart.
    EXPECT_NEAR(d, exact, 1e-3f) << p.transpose();
    worst = std::max(worst, std::abs(d - exact));
  }
  EXPECT_GT(checked, 200);
  EXPECT_EQ(sign_errors, 0);
  std::printf("mesh field vs exact mesh distance: worst %.2f mm over %d points\n", 1e3 * worst,
              checked);
}

TEST(BodyCollider, BoxesMissingTheBodyAndBadInput) {
  const synthetic::HeadShape shape;
  EXPECT_TRUE(collider_from_shape(shape, Vec3(5, 5, 5), Vec3(6, 6, 6)).empty());
  EXPECT_TRUE(collider_from_mesh(head(), Vec3(5, 5, 5), Vec3(6, 6, 6)).empty());
  EXPECT_TRUE(std::isinf(BodyCollider{}.signed_distance(Vec3::Zero())));
  EXPECT_THROW(collider_from_shape(shape, Vec3(1, 0, 0), Vec3(0, 1, 1)), std::invalid_argument);
  ColliderOptions o;
  o.cell = 0;
  EXPECT_THROW(collider_from_shape(shape, Vec3::Zero(), Vec3::Ones(), o), std::invalid_argument);
  o = {};
  o.max_nodes = 1000;
  EXPECT_THROW(collider_from_shape(shape, -Vec3::Ones(), Vec3::Ones(), o), std::invalid_argument);
  EXPECT_THROW(collider_from_mesh(MeshData{}, -Vec3::Ones(), Vec3::Ones()), std::invalid_argument);
  // An open mesh (one triangle) has no inside.
  MeshData tri;
  const auto a = tri.mesh.add_vertex({0, 0, 0}), b = tri.mesh.add_vertex({1, 0, 0}),
             d = tri.mesh.add_vertex({0, 1, 0});
  tri.mesh.add_face(a, b, d);
  try {
    collider_from_mesh(tri, -Vec3::Ones(), Vec3::Ones());
    ADD_FAILURE() << "an open mesh was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not closed"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ss::dynamics
