#include "core/metrics/resample.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace {

double chord(const ss::StrandSetData& set, std::size_t i) {
  return (set.positions.row(i + 1).cast<double>() - set.positions.row(i).cast<double>()).norm();
}

TEST(Resample, KeepsEndpointsAndUniformSpacing) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> step(0.0005f, 0.01f);
  // A straight strand with irregular vertex spacing.
  std::vector<Eigen::Vector3f> line;
  const Eigen::Vector3f dir = Eigen::Vector3f(1.0f, 2.0f, -0.5f).normalized();
  float t = 0.0f;
  for (int i = 0; i < 37; ++i, t += step(rng))
    line.push_back(Eigen::Vector3f(0.1f, 0.2f, 0.0f) + t * dir);
  // A finely sampled helix: chords of equal arc-length steps are equal to well under 1e-5.
  std::vector<Eigen::Vector3f> helix;
  for (int i = 0; i <= 2000; ++i) {
    const float a = 0.005f * static_cast<float>(i);
    helix.emplace_back(0.02f * std::cos(a), 0.01f * a, 0.02f * std::sin(a));
  }
  const ss::StrandSetData in = ss::StrandSetData::from_polylines({line, helix});
  const ss::StrandSetData out = ss::resample_strands(in, 100);
  ASSERT_EQ(out.validate(), "");
  ASSERT_EQ(out.strand_count(), 2u);
  for (std::size_t s = 0; s < 2; ++s) {
    ASSERT_EQ(out.strand_size(s), 100u);
    EXPECT_EQ(out.positions.row(out.offsets[s]), in.positions.row(in.offsets[s]));
    EXPECT_EQ(out.positions.row(out.offsets[s + 1] - 1), in.positions.row(in.offsets[s + 1] - 1));
    double length = 0.0;
    for (std::uint32_t i = in.offsets[s]; i + 1 < in.offsets[s + 1]; ++i) length += chord(in, i);
    const double spacing = length / 99.0;
    for (std::uint32_t i = out.offsets[s]; i + 1 < out.offsets[s + 1]; ++i)
      EXPECT_NEAR(chord(out, i), spacing, 1e-5) << "strand " << s << " point " << i;
  }
}

TEST(Resample, InterpolatesAttributesAndKeepsRootNormals) {
  ss::StrandSetData in =
      ss::StrandSetData::from_polylines({{Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(0, 1, 0)}});
  in.colors.resize(2, 3);
  in.colors << 0, 0, 0, 1, 0.5f, 0.25f;
  in.thickness.resize(2);
  in.thickness << 1e-4f, 3e-4f;
  in.root_normals.resize(1, 3);
  in.root_normals << 0, 0, 1;
  const ss::StrandSetData out = ss::resample_strands(in, 3);
  ASSERT_EQ(out.validate(), "");
  EXPECT_FLOAT_EQ(out.positions(1, 1), 0.5f);
  EXPECT_FLOAT_EQ(out.colors(1, 0), 0.5f);
  EXPECT_FLOAT_EQ(out.colors(1, 1), 0.25f);
  EXPECT_FLOAT_EQ(out.thickness(1), 2e-4f);
  EXPECT_EQ(out.root_normals.row(0), in.root_normals.row(0));
}

TEST(Resample, DropsSinglePointAndZeroLengthStrands) {
  const Eigen::Vector3f p(0.1f, 0.2f, 0.3f);
  const ss::StrandSetData in = ss::StrandSetData::from_polylines(
      {{p}, {p, p, p}, {p, p + Eigen::Vector3f(0, 0.01f, 0)}, {}});
  const ss::StrandSetData out = ss::resample_strands(in, 5);
  EXPECT_EQ(out.strand_count(), 1u);
  EXPECT_EQ(out.point_count(), 5u);
  EXPECT_EQ(ss::resample_strands(ss::StrandSetData{}, 100).strand_count(), 0u);
}

TEST(Resample, HandlesZeroLengthSegmentsInside) {
  const ss::StrandSetData in = ss::StrandSetData::from_polylines(
      {{Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(0, 0.5f, 0),
        Eigen::Vector3f(0, 0.5f, 0), Eigen::Vector3f(0, 1, 0)}});
  const ss::StrandSetData out = ss::resample_strands(in, 5);
  ASSERT_EQ(out.strand_count(), 1u);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(out.positions(i, 1), 0.25 * i, 1e-7);
}

TEST(Resample, RejectsBadInput) {
  ss::StrandSetData in =
      ss::StrandSetData::from_polylines({{Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(0, 1, 0)}});
  EXPECT_THROW(ss::resample_strands(in, 1), std::invalid_argument);
  in.positions(1, 2) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(ss::resample_strands(in, 100), std::invalid_argument);
  ss::StrandSetData broken =
      ss::StrandSetData::from_polylines({{Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(0, 1, 0)}});
  broken.offsets.back() = 7;
  EXPECT_THROW(ss::resample_strands(broken, 100), std::invalid_argument);
}

}  // namespace
