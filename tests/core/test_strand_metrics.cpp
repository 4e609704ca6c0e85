#include "core/metrics/strand_metrics.hpp"

#include "core/synthetic/hairstyle.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace {

using ss::MetricOptions;
using ss::PrfScore;
using ss::StrandSetData;

constexpr double kPi = 3.14159265358979323846;

// `count` straight strands along +x, 1 mm between points, 10 mm between strands (in z), all
// offset by `shift`.
std::vector<std::vector<Eigen::Vector3f>> lines(int count, int points,
                                                Eigen::Vector3f shift = Eigen::Vector3f::Zero()) {
  std::vector<std::vector<Eigen::Vector3f>> out(count);
  for (int s = 0; s < count; ++s)
    for (int i = 0; i < points; ++i)
      out[s].push_back(Eigen::Vector3f(0.001f * i, 0.1f, 0.01f * s) + shift);
  return out;
}

MetricOptions raw_options() {
  MetricOptions o;
  o.resample_gt = false;
  o.match_strand_count = false;
  return o;
}

void expect_scores(const std::vector<PrfScore>& scores, const std::vector<PrfScore>& expected) {
  ASSERT_EQ(scores.size(), expected.size());
  for (std::size_t k = 0; k < scores.size(); ++k) {
    EXPECT_NEAR(scores[k].precision, expected[k].precision, 1e-12) << "threshold " << k;
    EXPECT_NEAR(scores[k].recall, expected[k].recall, 1e-12) << "threshold " << k;
    EXPECT_NEAR(scores[k].f, expected[k].f, 1e-12) << "threshold " << k;
  }
}

void expect_same_both_ways(const StrandSetData& pred, const StrandSetData& gt,
                           const MetricOptions& options, const std::vector<PrfScore>& expected) {
  expect_scores(ss::strand_prf(pred, gt, ss::kDefaultMetricThresholds, options), expected);
  expect_scores(ss::strand_prf_bruteforce(pred, gt, ss::kDefaultMetricThresholds, options),
                expected);
}

const PrfScore kAll{1, 1, 1};
const PrfScore kNone{0, 0, 0};

TEST(StrandMetrics, IdenticalSetsScoreFull) {
  const StrandSetData gt = StrandSetData::from_polylines(lines(10, 100));
  expect_same_both_ways(gt, gt, raw_options(), {kAll, kAll, kAll});
  expect_same_both_ways(gt, gt, MetricOptions{}, {kAll, kAll, kAll});
}

TEST(StrandMetrics, ScaleAppliesToPrediction) {
  const StrandSetData gt = StrandSetData::from_polylines(lines(5, 50));
  StrandSetData pred_mm = gt;
  pred_mm.positions *= 1000.0f;
  MetricOptions o = raw_options();
  expect_scores(ss::strand_prf(pred_mm, gt, ss::kDefaultMetricThresholds, o),
                {kNone, kNone, kNone});
  o.scale = 0.001;
  expect_same_both_ways(pred_mm, gt, o, {kAll, kAll, kAll});
}

TEST(StrandMetrics, ZeroLengthSegmentsAreSkipped) {
  auto strands = lines(3, 20);
  StrandSetData gt = StrandSetData::from_polylines(strands);
  strands[1].insert(strands[1].begin() + 5, strands[1][5]);  // a duplicated vertex
  const StrandSetData pred = StrandSetData::from_polylines(strands);
  expect_same_both_ways(pred, gt, raw_options(), {kAll, kAll, kAll});
}

TEST(StrandMetrics, ShiftOfTwoAndAHalfMillimetres) {
  const StrandSetData gt = StrandSetData::from_polylines(lines(10, 100));
  const StrandSetData pred =
      StrandSetData::from_polylines(lines(10, 100, Eigen::Vector3f(0, 0.0025f, 0)));
  expect_same_both_ways(pred, gt, raw_options(), {kNone, kAll, kAll});
  expect_same_both_ways(pred, gt, MetricOptions{}, {kNone, kAll, kAll});
}

TEST(StrandMetrics, DirectionsTwentyFiveDegreesApart) {
  // One two-point predicted strand at every ground-truth point, turned 25° about z: same
  // positions, directions 25° off (and the sign of a direction must not matter).
  const auto gt_strands = lines(4, 30);
  const StrandSetData gt = StrandSetData::from_polylines(gt_strands);
  std::vector<std::vector<Eigen::Vector3f>> pred_strands;
  const float a = static_cast<float>(25.0 * kPi / 180.0);
  for (const auto& s : gt_strands)
    for (std::size_t i = 0; i + 1 < s.size(); ++i) {
      const float sign = i % 2 ? 1.0f : -1.0f;
      pred_strands.push_back(
          {s[i], s[i] + sign * 0.0005f * Eigen::Vector3f(std::cos(a), std::sin(a), 0)});
    }
  const StrandSetData pred = StrandSetData::from_polylines(pred_strands);
  expect_same_both_ways(pred, gt, raw_options(), {kNone, kAll, kAll});
}

TEST(StrandMetrics, AsymmetricSetsGiveKnownPrecisionAndRecall) {
  const StrandSetData gt = StrandSetData::from_polylines(lines(10, 100));
  // Prediction covers 4 of the 10 strands: everything predicted is right, 40% recalled.
  const StrandSetData partial = StrandSetData::from_polylines(lines(4, 100));
  const PrfScore p4{1.0, 0.4, 2 * 0.4 / 1.4};
  expect_same_both_ways(partial, gt, raw_options(), {p4, p4, p4});
  // Prediction has 5 extra strands 1 m away: 10 of 15 predicted strands right, all recalled.
  auto strands = lines(10, 100);
  for (const auto& s : lines(5, 100, Eigen::Vector3f(0, 1, 0))) strands.push_back(s);
  const StrandSetData extra = StrandSetData::from_polylines(strands);
  const double p = 10.0 / 15.0;
  const PrfScore p15{p, 1.0, 2 * p / (p + 1)};
  expect_same_both_ways(extra, gt, raw_options(), {p15, p15, p15});
}

TEST(StrandMetrics, SubsamplesPredictionToGroundTruthStrandCount) {
  const StrandSetData gt = StrandSetData::from_polylines(lines(10, 100));
  auto strands = lines(10, 100);
  for (const auto& s : lines(10, 100, Eigen::Vector3f(0, 1, 0))) strands.push_back(s);
  const StrandSetData pred = StrandSetData::from_polylines(strands);
  MetricOptions o = raw_options();
  o.match_strand_count = true;
  bool seen_partial = false;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    o.seed = seed;
    const auto a = ss::strand_prf(pred, gt, ss::kDefaultMetricThresholds, o);
    const auto b = ss::strand_prf(pred, gt, ss::kDefaultMetricThresholds, o);
    const auto c = ss::strand_prf_bruteforce(pred, gt, ss::kDefaultMetricThresholds, o);
    // 10 predicted strands are drawn, so precision counts near strands out of 10.
    const double near_strands = a[0].precision * 10.0;
    EXPECT_NEAR(near_strands, std::round(near_strands), 1e-9);
    EXPECT_NEAR(a[0].recall, a[0].precision, 1e-12);
    EXPECT_EQ(a[0].precision, b[0].precision);
    EXPECT_EQ(a[0].precision, c[0].precision);
    if (a[0].precision > 0.0 && a[0].precision < 1.0) seen_partial = true;
  }
  EXPECT_TRUE(seen_partial);
}

TEST(StrandMetrics, EmptySetsScoreZero) {
  const StrandSetData gt = StrandSetData::from_polylines(lines(3, 10));
  const StrandSetData empty;
  expect_same_both_ways(empty, gt, MetricOptions{}, {kNone, kNone, kNone});
  expect_same_both_ways(gt, empty, MetricOptions{}, {kNone, kNone, kNone});
  expect_same_both_ways(empty, empty, MetricOptions{}, {kNone, kNone, kNone});
  // Strands without a segment contribute no point.
  const StrandSetData single = StrandSetData::from_polylines({{Eigen::Vector3f(0, 0, 0)}});
  expect_same_both_ways(single, gt, raw_options(), {kNone, kNone, kNone});
}

TEST(StrandMetrics, RejectsBadInput) {
  const StrandSetData good = StrandSetData::from_polylines(lines(3, 10));
  StrandSetData nan = good;
  nan.positions(4, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(ss::strand_prf(nan, good), std::invalid_argument);
  EXPECT_THROW(ss::strand_prf(good, nan), std::invalid_argument);
  EXPECT_THROW(ss::strand_prf_bruteforce(nan, good), std::invalid_argument);
  StrandSetData broken = good;
  broken.offsets[1] = 1000;
  EXPECT_THROW(ss::strand_prf(broken, good), std::invalid_argument);
  MetricOptions o;
  o.scale = 0.0;
  EXPECT_THROW(ss::strand_prf(good, good, ss::kDefaultMetricThresholds, o), std::invalid_argument);
  o.scale = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ss::strand_prf(good, good, ss::kDefaultMetricThresholds, o), std::invalid_argument);
  o = MetricOptions{};
  o.gt_points = 1;
  EXPECT_THROW(ss::strand_prf(good, good, ss::kDefaultMetricThresholds, o), std::invalid_argument);
  const std::vector<ss::MetricThreshold> bad_radius{{-0.002, 20}};
  EXPECT_THROW(ss::strand_prf(good, good, bad_radius), std::invalid_argument);
  const std::vector<ss::MetricThreshold> bad_angle{{0.002, 120}};
  EXPECT_THROW(ss::strand_prf(good, good, bad_angle), std::invalid_argument);
}

TEST(StrandMetrics, KdTreeEqualsBruteforceOnRandomHair) {
  const ss::MeshData head = ss::synthetic::make_head_bust();
  ss::synthetic::HairParams params = ss::synthetic::hair_params(ss::synthetic::HairPreset::Wavy);
  params.strands = 2000;
  params.points_per_strand = 40;
  params.seed = 3;
  const StrandSetData gt = ss::synthetic::grow_hairstyle(head, params);
  params.seed = 4;
  params.points_per_strand = 60;
  params.strands = 2500;
  StrandSetData pred = ss::synthetic::grow_hairstyle(head, params);
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, 0.001f);
  for (Eigen::Index i = 0; i < pred.positions.rows(); ++i)
    for (int c = 0; c < 3; ++c) pred.positions(i, c) += noise(rng);

  const std::vector<ss::MetricThreshold> thresholds{
      {0.002, 20}, {0.003, 30}, {0.004, 40}, {0.001, 60}, {0.0035, 5}};
  const auto fast = ss::strand_prf(pred, gt, thresholds);
  const auto slow = ss::strand_prf_bruteforce(pred, gt, thresholds);
  ASSERT_EQ(fast.size(), thresholds.size());
  for (std::size_t k = 0; k < fast.size(); ++k) {
    EXPECT_EQ(fast[k].precision, slow[k].precision) << k;
    EXPECT_EQ(fast[k].recall, slow[k].recall) << k;
    EXPECT_EQ(fast[k].f, slow[k].f) << k;
    EXPECT_GT(fast[k].precision, 0.02) << k;
    EXPECT_LT(fast[k].precision, 0.98) << k;
    EXPECT_GT(fast[k].recall, 0.02) << k;
    EXPECT_LT(fast[k].recall, 0.98) << k;
  }
  // Looser thresholds never score lower.
  EXPECT_LE(fast[0].precision, fast[1].precision);
  EXPECT_LE(fast[1].precision, fast[2].precision);
  EXPECT_LE(fast[0].recall, fast[1].recall);
  EXPECT_LE(fast[1].recall, fast[2].recall);
}

TEST(StrandMetrics, JsonTableInPercent) {
  const std::vector<PrfScore> scores{{0.5, 0.25, 1.0 / 3.0}, {1, 1, 1}, {0, 0, 0}};
  const nlohmann::json table = ss::prf_table_json(scores);
  ASSERT_EQ(table.size(), 3u);
  EXPECT_DOUBLE_EQ(table.at("2/20").at("precision").get<double>(), 50.0);
  EXPECT_DOUBLE_EQ(table.at("2/20").at("recall").get<double>(), 25.0);
  EXPECT_DOUBLE_EQ(table.at("2/20").at("f").get<double>(), 100.0 / 3.0);
  EXPECT_DOUBLE_EQ(table.at("3/30").at("f").get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(table.at("4/40").at("recall").get<double>(), 0.0);
  EXPECT_THROW(ss::prf_table_json({scores[0]}), std::invalid_argument);
}

}  // namespace
