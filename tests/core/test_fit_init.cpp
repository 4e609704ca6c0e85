// Fit initialisations: the generic groom and strands grown along the maps in the volume.
#include "core/fit/fit_init.hpp"
#include "core/fit/fit_synthetic.hpp"
#include "core/fit/fit_terms.hpp"
#include "core/geom/surface_query.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ss::fit {
namespace {

const SyntheticFitScene& scene() {
  static const SyntheticFitScene s = [] {
    SyntheticFitSceneOptions o;
    o.strands = 300;
    o.views = 8;
    o.size = 96;
    return make_synthetic_fit_scene(o);
  }();
  return s;
}

TEST(FitInit, GroomGrowsStraightStrandsFromTheScalp) {
  InitOptions o;
  o.strands = 120;
  o.points = 50;
  o.length = 0.15f;
  const StrandParam p = init_groom(scene().head, o);
  ASSERT_EQ(p.strand_count(), 120u);
  EXPECT_EQ(p.points, 50);
  const geom::SurfaceQuery query({geom::SurfaceMesh{std::make_shared<MeshData>(scene().head)}});
  Points x;
  param_points(p, &x);
  for (std::size_t s = 0; s < p.strand_count(); ++s) {
    const Eigen::Vector3f root = p.roots.row(static_cast<Eigen::Index>(s)).cast<float>();
    const geom::SurfaceHit hit = query.closest_point(root);
    ASSERT_TRUE(hit.valid());
    EXPECT_LT(hit.distance, 1e-4f);
    // At most the given length and nearly straight: blending straight guides of different
    // directions (in their root frames) shortens and bends the fibres a little.
    const Eigen::Index b = static_cast<Eigen::Index>(s) * 50;
    double arc = 0;
    for (int l = 1; l < 50; ++l) arc += (x.row(b + l) - x.row(b + l - 1)).norm();
    EXPECT_LE(arc, 0.15 + 1e-6) << s;
    EXPECT_GT(arc, 0.75 * 0.15) << s;
    EXPECT_GT((x.row(b + 49) - x.row(b)).norm(), 0.7 * 0.15) << s;
    // Root frames are orthonormal and right-handed.
    EXPECT_NEAR((p.frames[s].transpose() * p.frames[s] - Eigen::Matrix3d::Identity()).norm(), 0,
                1e-5);
    EXPECT_NEAR(p.frames[s].determinant(), 1, 1e-5);
  }
}

TEST(FitInit, GrowFollowsTheMapsBetterThanTheGroom) {
  FitProblemOptions po;
  po.hull_cell = 0.008f;
  po.depth_size = 48;
  const FitProblem problem = build_fit_problem(scene().views, scene().head, nullptr, po);
  InitOptions o;
  o.strands = 200;
  o.length = 0.25f;
  const StrandParam groom = init_groom(scene().head, o);
  const StrandParam grow = init_grow(problem, scene().head, o);
  ASSERT_EQ(grow.strand_count(), 200u);
  EXPECT_EQ(grow.roots, groom.roots);
  Points xg, xw;
  param_points(groom, &xg);
  param_points(grow, &xw);
  const double og = orientation_term(problem, xg, 100, {}, 1, nullptr);
  const double ow = orientation_term(problem, xw, 100, {}, 1, nullptr);
  const double vg = volume_term(problem, xg, 100, 0.01, 1, nullptr);
  const double vw = volume_term(problem, xw, 100, 0.01, 1, nullptr);
  EXPECT_LT(vw, 0.5 * vg);
  // Per visible segment, grown strands disagree less with the maps.
  EXPECT_LT(ow, og);
}

TEST(FitInit, EmptyScalpIsAnError) {
  MeshData bare = scene().head;
  for (auto& l : bare.labels)
    if (l == static_cast<std::uint8_t>(RegionLabel::Scalp))
      l = static_cast<std::uint8_t>(RegionLabel::Face);
  try {
    init_groom(bare);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("empty scalp"), std::string::npos) << e.what();
  }
  MeshData unlabelled = scene().head;
  unlabelled.labels.clear();
  EXPECT_THROW(init_groom(unlabelled), std::invalid_argument);
  InitOptions o;
  o.strands = 0;
  EXPECT_THROW(init_groom(scene().head, o), std::invalid_argument);
  o.strands = 10;
  o.length = -1;
  EXPECT_THROW(init_groom(scene().head, o), std::invalid_argument);
}

}  // namespace
}  // namespace ss::fit
