#include "core/scan/hair_region.hpp"
#include "core/scan/temporal_average.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "core/scan_synthetic.hpp"

namespace {

using ss::scan::ViewMesh;

struct Scores {
  int hair = 0, hair_found = 0, body = 0, body_as_hair = 0;
};

Scores score(const ViewMesh& m, const ss::test::ViewTruth& truth) {
  Scores s;
  for (std::size_t i = 0; i < m.size(); ++i) {
    const bool hair = truth.hair[m.pixel[i]];
    (hair ? s.hair : s.body) += 1;
    if (m.hair[i]) (hair ? s.hair_found : s.body_as_hair) += 1;
  }
  return s;
}

TEST(HairRegion, NoisyCapIsHairBodyIsNot) {
  const auto k = ss::test::sr4000();
  const auto body = ss::test::default_body();
  for (double angle : {0.0, 2.4}) {
    const auto truth = ss::test::render_truth(body, k, angle);
    ViewMesh m = ss::scan::average_view_mesh(ss::test::make_view(truth, k, 40, 9));
    const auto region = ss::scan::label_hair_region(m);
    EXPECT_FALSE(region.used_fallback);
    const Scores s = score(m, truth);
    ASSERT_GT(s.hair, 150) << angle;
    EXPECT_EQ(region.hair_vertices, s.hair_found + s.body_as_hair);
    EXPECT_GT(s.hair_found, 0.9 * s.hair) << angle;
    EXPECT_LT(s.body_as_hair, 0.02 * s.body) << angle;
  }
}

TEST(HairRegion, VarianceAloneAlsoWorks) {
  const auto k = ss::test::sr4000();
  const auto truth = ss::test::render_truth(ss::test::default_body(), k, 0.8);
  ViewMesh m = ss::scan::average_view_mesh(ss::test::make_view(truth, k, 40, 4));
  ss::scan::HairRegionOptions options;
  options.amplitude_weight = 0;
  ss::scan::label_hair_region(m, options);
  const Scores s = score(m, truth);
  EXPECT_GT(s.hair_found, 0.9 * s.hair);
  EXPECT_LT(s.body_as_hair, 0.02 * s.body);
}

TEST(HairRegion, NoHairFallsBackToTheFixedThreshold) {
  const auto k = ss::test::sr4000();
  auto body = ss::test::default_body();
  body.parts.pop_back();  // no hair cap: a bald head
  const auto truth = ss::test::render_truth(body, k, 0.0);
  ViewMesh m = ss::scan::average_view_mesh(ss::test::make_view(truth, k, 40, 3));
  const auto region = ss::scan::label_hair_region(m);
  EXPECT_TRUE(region.used_fallback);
  EXPECT_LT(region.hair_vertices, int(m.size() / 100));
}

TEST(HairRegion, SpecklesAreCleanedAndHolesFilled) {
  // A flat 60 x 40 patch: a hair block with a small stable hole, plus isolated noisy pixels.
  ViewMesh m;
  m.width = 60;
  m.height = 40;
  for (int v = 0; v < 40; ++v)
    for (int u = 0; u < 60; ++u) {
      const bool block = u >= 30 && u < 50 && v >= 10 && v < 30;
      const bool hole = u >= 38 && u < 41 && v >= 18 && v < 21;
      const bool speck = (u == 5 && v == 5) || (u == 12 && v == 30);
      m.points.emplace_back(u * 0.005f, v * 0.005f, 1.0f);
      m.normals.emplace_back(0, 0, -1);
      m.pixel.push_back(v * 60 + u);
      m.depth_variance.push_back(((block && !hole) || speck) ? 4e-4f : 1e-5f);
      m.amplitude.push_back(0.6f);
    }
  const auto region = ss::scan::detect_hair_region(m);
  EXPECT_FALSE(region.used_fallback);
  EXPECT_EQ(region.hair_vertices, 400);  // the block with its hole filled, no specks
  for (int v = 0; v < 40; ++v)
    for (int u = 0; u < 60; ++u)
      EXPECT_EQ(region.hair[v * 60 + u], u >= 30 && u < 50 && v >= 10 && v < 30) << u << "," << v;
}

TEST(HairRegion, BadArraysAreRejected) {
  ViewMesh m;
  m.width = 4;
  m.height = 4;
  m.points.resize(2);
  m.pixel = {0, 1};
  m.depth_variance = {0, 0};
  m.amplitude = {0};
  EXPECT_THROW(ss::scan::detect_hair_region(m), std::invalid_argument);
  m.amplitude = {0, 0};
  m.pixel = {0, 16};
  EXPECT_THROW(ss::scan::detect_hair_region(m), std::invalid_argument);
  m.pixel = {3, 3};
  EXPECT_THROW(ss::scan::detect_hair_region(m), std::invalid_argument);
}

}  // namespace
