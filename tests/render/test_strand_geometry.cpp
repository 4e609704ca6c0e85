#include <gtest/gtest.h>

#include <set>

#include "render/strand_geometry.hpp"

namespace ss {
namespace {

StrandSetData make_strands(std::size_t count, std::uint32_t points) {
  StrandSetData s = StrandSetData::uniform(count, points);
  for (std::size_t k = 0; k < count; ++k)
    for (std::uint32_t i = 0; i < points; ++i)
      s.positions.row(s.offsets[k] + i) << static_cast<float>(k), -0.01f * i, 0.f;
  return s;
}

TEST(StrandGeometry, TangentsParamsAndColours) {
  const float grey[3] = {0.5f, 0.5f, 0.5f};
  const StrandGeometry g = build_strand_geometry(make_strands(3, 5), grey);
  ASSERT_EQ(g.vertices.size(), 15u);
  for (const StrandVertex& v : g.vertices) {
    EXPECT_NEAR(v.tangent[1], -1.f, 1e-6f);  // strands grow straight down
    EXPECT_FLOAT_EQ(v.color[0], 0.5f);
  }
  EXPECT_FLOAT_EQ(g.vertices[0].param, 0.f);
  EXPECT_FLOAT_EQ(g.vertices[4].param, 1.f);
  EXPECT_FLOAT_EQ(g.vertices[2].param, 0.5f);
}

TEST(StrandGeometry, EveryPrefixIsWholeStrands) {
  const float c[3] = {1, 1, 1};
  StrandSetData s = make_strands(100, 10);
  const StrandGeometry g = build_strand_geometry(s, c);
  EXPECT_EQ(g.strip_indices.size(), 100u * 11);  // ten points and a restart per strand
  EXPECT_EQ(g.index_count_for(1.f), g.strip_indices.size());
  EXPECT_EQ(g.index_count_for(0.1f), 10u * 11);
  EXPECT_EQ(g.index_count_for(0.f), 11u);  // at least one strand
  EXPECT_EQ(g.segment_count_for(1.f), 900u);
  EXPECT_EQ(g.segment_count_for(0.1f), 90u);
  // Every prefix ends with a restart; each strip runs over consecutive points of one strand; every
  // point appears once.
  std::set<std::uint32_t> seen;
  for (std::size_t k = 1; k < g.index_prefix.size(); ++k) {
    EXPECT_EQ(g.strip_indices[g.index_prefix[k] - 1], kStripRestart);
    for (std::uint32_t i = g.index_prefix[k - 1]; i + 2 < g.index_prefix[k]; ++i)
      EXPECT_EQ(g.strip_indices[i] + 1, g.strip_indices[i + 1]);
  }
  for (std::uint32_t i : g.strip_indices)
    if (i != kStripRestart) seen.insert(i);
  EXPECT_EQ(seen.size(), 1000u);
}

TEST(StrandGeometry, LevelOfDetailSpreadsOverTheSet) {
  const float c[3] = {1, 1, 1};
  const StrandGeometry g = build_strand_geometry(make_strands(1000, 4), c);
  // The first tenth of the draw order should reach into every tenth of the strand index range.
  std::set<std::uint32_t> deciles;
  for (std::uint32_t i = 0; i < g.index_count_for(0.1f); ++i)
    if (g.strip_indices[i] != kStripRestart) deciles.insert(g.strip_indices[i] / 4 / 100);
  EXPECT_EQ(deciles.size(), 10u);
}

TEST(StrandGeometry, SinglePointStrandsAndEmptySets) {
  const float c[3] = {1, 1, 1};
  StrandSetData s = StrandSetData::uniform(2, 1);
  const StrandGeometry g = build_strand_geometry(s, c);
  EXPECT_EQ(g.vertices.size(), 2u);
  EXPECT_TRUE(g.strip_indices.empty());
  EXPECT_EQ(g.index_count_for(1.f), 0u);
  EXPECT_EQ(build_strand_geometry(StrandSetData{}, c).index_count_for(1.f), 0u);
}

}  // namespace
}  // namespace ss
