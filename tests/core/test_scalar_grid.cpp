// Tests of the sampled scalar grid: trilinear interpolation and its gradient are exact for
// linear fields, points outside take the clamped value, and bad sizes are refused.
#include "core/geom/scalar_grid.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace ss::geom {
namespace {

using Vec3 = Eigen::Vector3f;

TEST(ScalarGrid, TrilinearIsExactForLinearFields) {
  ScalarGrid g;
  g.allocate(Vec3(-1, 0.5f, 2), 0.25f, 9, 7, 5);
  const Vec3 a(0.3f, -1.2f, 2.0f);
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) g.values[g.index(i, j, k)] = a.dot(g.position(i, j, k)) + 0.7f;
  EXPECT_EQ(g.node_count(), 9u * 7u * 5u);
  for (const Vec3& p : {Vec3(-0.9f, 0.6f, 2.1f), Vec3(0.77f, 1.9f, 2.99f), Vec3(-1, 0.5f, 2)}) {
    ASSERT_TRUE(g.contains(p));
    Vec3 grad;
    EXPECT_NEAR(g.sample(p, &grad), a.dot(p) + 0.7f, 1e-5f);
    EXPECT_NEAR(g.sample(p), a.dot(p) + 0.7f, 1e-5f);
    EXPECT_TRUE(grad.isApprox(a, 1e-4f)) << grad.transpose();
  }
  // Outside: the value at the nearest box point, no gradient along the clamped axis.
  const Vec3 out(5, 1, 2.5f);
  EXPECT_FALSE(g.contains(out));
  EXPECT_TRUE(g.clamp(out).isApprox(Vec3(1, 1, 2.5f)));
  Vec3 grad;
  EXPECT_NEAR(g.sample(out, &grad), a.dot(g.clamp(out)) + 0.7f, 1e-5f);
  EXPECT_EQ(grad.x(), 0.0f);
  EXPECT_NEAR(grad.y(), a.y(), 1e-4f);
}

TEST(ScalarGrid, RejectsBadSizes) {
  ScalarGrid g;
  EXPECT_TRUE(g.empty());
  EXPECT_THROW(g.allocate(Vec3::Zero(), 0.1f, 1, 4, 4), std::invalid_argument);
  EXPECT_THROW(g.allocate(Vec3::Zero(), 0.0f, 4, 4, 4), std::invalid_argument);
  EXPECT_THROW(g.allocate(Vec3(NAN, 0, 0), 0.1f, 4, 4, 4), std::invalid_argument);
}

}  // namespace
}  // namespace ss::geom
