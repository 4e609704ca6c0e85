#include "core/metrics/strand_metrics.hpp"

#include "core/metrics/resample.hpp"
#include "core/metrics/scalp_cap_pair.hpp"
#include "core/synthetic/hairstyle.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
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

TEST(StrandMetrics, GridEqualsBruteforceOnRandomHair) {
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

// The definition, pair by pair, independent of any search structure: the points and unit
// directions as strand_prf extracts them (double, then float), every query against every
// target with the exact double test. No resampling, no subsampling, scale 1.
struct OrientedPoints {
  std::vector<std::array<float, 3>> pos, dir;
};

OrientedPoints oriented_points(const StrandSetData& set) {
  OrientedPoints out;
  for (std::size_t s = 0; s < set.strand_count(); ++s)
    for (std::uint32_t i = set.offsets[s]; i + 1 < set.offsets[s + 1]; ++i) {
      if (set.positions.row(i) == set.positions.row(i + 1)) continue;
      const Eigen::RowVector3d p = set.positions.row(i).cast<double>();
      const Eigen::RowVector3d d = set.positions.row(i + 1).cast<double>() - p;
      const double length = d.norm();
      out.pos.push_back(
          {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])});
      out.dir.push_back({static_cast<float>(d[0] / length), static_cast<float>(d[1] / length),
                         static_cast<float>(d[2] / length)});
    }
  return out;
}

std::vector<std::uint64_t> all_pairs_matched(const OrientedPoints& query,
                                             const OrientedPoints& target,
                                             const std::vector<ss::MetricThreshold>& thresholds) {
  std::vector<std::uint64_t> matched(thresholds.size(), 0);
  std::vector<double> r2, cos_min;
  for (const auto& t : thresholds) {
    r2.push_back(t.radius_m * t.radius_m);
    cos_min.push_back(std::cos(t.angle_deg * kPi / 180.0));
  }
  for (std::size_t i = 0; i < query.pos.size(); ++i) {
    std::vector<bool> hit(thresholds.size(), false);
    for (std::size_t j = 0; j < target.pos.size(); ++j) {
      const double dx = static_cast<double>(query.pos[i][0]) - target.pos[j][0];
      const double dy = static_cast<double>(query.pos[i][1]) - target.pos[j][1];
      const double dz = static_cast<double>(query.pos[i][2]) - target.pos[j][2];
      const double d2 = dx * dx + dy * dy + dz * dz;
      const double c = std::abs(static_cast<double>(query.dir[i][0]) * target.dir[j][0] +
                                static_cast<double>(query.dir[i][1]) * target.dir[j][1] +
                                static_cast<double>(query.dir[i][2]) * target.dir[j][2]);
      for (std::size_t k = 0; k < thresholds.size(); ++k)
        if (d2 <= r2[k] && c >= cos_min[k]) hit[k] = true;
    }
    for (std::size_t k = 0; k < thresholds.size(); ++k) matched[k] += hit[k];
  }
  return matched;
}

std::vector<PrfScore> all_pairs_prf(const StrandSetData& pred, const StrandSetData& gt,
                                    const std::vector<ss::MetricThreshold>& thresholds) {
  const OrientedPoints p = oriented_points(pred), g = oriented_points(gt);
  const auto pm = all_pairs_matched(p, g, thresholds), gm = all_pairs_matched(g, p, thresholds);
  std::vector<PrfScore> scores(thresholds.size());
  for (std::size_t k = 0; k < scores.size(); ++k) {
    PrfScore& s = scores[k];
    s.precision = p.pos.empty() ? 0.0 : static_cast<double>(pm[k]) / p.pos.size();
    s.recall = g.pos.empty() ? 0.0 : static_cast<double>(gm[k]) / g.pos.size();
    s.f = s.precision + s.recall > 0 ? 2 * s.precision * s.recall / (s.precision + s.recall) : 0;
  }
  return scores;
}

void expect_identical(const std::vector<PrfScore>& a, const std::vector<PrfScore>& b,
                      const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].precision, b[k].precision) << what << " threshold " << k;
    EXPECT_EQ(a[k].recall, b[k].recall) << what << " threshold " << k;
    EXPECT_EQ(a[k].f, b[k].f) << what << " threshold " << k;
  }
}

// Both paths against the definition, raw options (positions as given).
void expect_equal_to_all_pairs(const StrandSetData& pred, const StrandSetData& gt,
                               const std::vector<ss::MetricThreshold>& thresholds) {
  const auto reference = all_pairs_prf(pred, gt, thresholds);
  expect_identical(ss::strand_prf(pred, gt, thresholds, raw_options()), reference, "strand_prf");
  expect_identical(ss::strand_prf_bruteforce(pred, gt, thresholds, raw_options()), reference,
                   "strand_prf_bruteforce");
}

const std::vector<ss::MetricThreshold> kManyThresholds{
    {0.002, 20}, {0.003, 30}, {0.004, 40}, {0.001, 60}, {0.0035, 5}, {0.0025, 0}, {0.0015, 90}};

ss::ScalpCapParams small_cap(std::uint64_t seed, std::size_t strands = 300) {
  ss::ScalpCapParams cap;
  cap.strands = strands;
  cap.points_per_strand = 30;
  cap.cap_angle_deg = 25.0;  // a small patch, so that the few strands are as dense as real hair
  cap.seed = seed;
  return cap;
}

TEST(StrandMetrics, ImperfectPairsEqualAllPairs) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const StrandSetData gt = ss::grow_scalp_cap(small_cap(seed));
    ss::PerturbParams perturb;
    perturb.points_per_strand = 24;
    perturb.seed = seed + 100;
    const StrandSetData pred = ss::perturb_strands(gt, perturb);
    SCOPED_TRACE(seed);
    expect_equal_to_all_pairs(pred, gt, kManyThresholds);
    // Imperfect: every default threshold scores strictly between nothing and everything.
    const auto scores = ss::strand_prf(pred, gt, kManyThresholds, raw_options());
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_GT(scores[k].precision, 0.05) << k;
      EXPECT_LT(scores[k].precision, 0.95) << k;
      EXPECT_GT(scores[k].recall, 0.05) << k;
      EXPECT_LT(scores[k].recall, 0.999) << k;
    }
  }
}

TEST(StrandMetrics, ImperfectPairWithTheProtocolEqualsAllPairs) {
  // Same strand count, so the protocol only resamples the ground truth to 100 points.
  const StrandSetData gt = ss::grow_scalp_cap(small_cap(7, 120));
  const StrandSetData pred = ss::perturb_strands(gt, {});
  const auto reference = all_pairs_prf(pred, ss::resample_strands(gt, 100), kManyThresholds);
  expect_identical(ss::strand_prf(pred, gt, kManyThresholds), reference, "strand_prf");
  expect_identical(ss::strand_prf_bruteforce(pred, gt, kManyThresholds), reference,
                   "strand_prf_bruteforce");
}

TEST(StrandMetrics, PairsExactlyAtTheThresholdsEqualAllPairs) {
  // One-point ground-truth strands (two vertices along +x), each with a predicted one-point
  // strand beside it at a distance within a few float ulps of a threshold radius (the ulp of
  // the coordinates is 7.5e-9 m) and an angle within rounding of the threshold angle, on both
  // sides; pairs 5 cm apart so that each point only sees its partner.
  std::vector<std::vector<Eigen::Vector3f>> gt_strands, pred_strands;
  const std::vector<std::pair<double, double>> edges{{0.002, 20}, {0.003, 30}, {0.004, 40}};
  int n = 0;
  for (const auto& [r, a] : edges)
    for (int dr = -6; dr <= 6; ++dr)
      for (int da = -6; da <= 6; ++da, ++n) {
        const Eigen::Vector3f root(0.05f * static_cast<float>(n % 40), 0.1f,
                                   0.05f * static_cast<float>(n / 40));
        gt_strands.push_back({root, root + Eigen::Vector3f(0.003f, 0, 0)});
        const double radius = r + dr * 3e-9;
        const double angle = (a + da * 1e-4) * kPi / 180.0;
        const Eigen::Vector3f p = root + Eigen::Vector3f(0, static_cast<float>(radius), 0);
        const Eigen::Vector3f d(static_cast<float>(std::cos(angle)),
                                static_cast<float>(std::sin(angle)), 0.0f);
        pred_strands.push_back({p, p + 0.003f * d});
      }
  // A few without a segment (one vertex) on both sides: they contribute no point.
  pred_strands.push_back({Eigen::Vector3f(0, 0.1f, 0)});
  gt_strands.push_back({Eigen::Vector3f(0.001f, 0.1f, 0)});
  const StrandSetData gt = StrandSetData::from_polylines(gt_strands);
  const StrandSetData pred = StrandSetData::from_polylines(pred_strands);
  const std::vector<ss::MetricThreshold> thresholds(ss::kDefaultMetricThresholds.begin(),
                                                    ss::kDefaultMetricThresholds.end());
  expect_equal_to_all_pairs(pred, gt, thresholds);
  // The pairs straddle each boundary: some match, some do not.
  const auto scores = ss::strand_prf(pred, gt, thresholds, raw_options());
  for (std::size_t k = 0; k < scores.size(); ++k) {
    EXPECT_GT(scores[k].precision, 0.0) << k;
    EXPECT_LT(scores[k].precision, 1.0) << k;
  }
}

TEST(StrandMetrics, DegenerateLayoutsEqualAllPairs) {
  const StrandSetData base = ss::grow_scalp_cap(small_cap(3));
  ss::PerturbParams perturb;
  perturb.points_per_strand = 20;
  StrandSetData pred = ss::perturb_strands(base, perturb);
  // Far outliers (2 km away) stretch the bounding box beyond any fine grid.
  auto strands = lines(3, 10, Eigen::Vector3f(2e3f, -2e3f, 1e3f));
  for (std::size_t s = 0; s < pred.strand_count(); ++s) {
    std::vector<Eigen::Vector3f> polyline;
    for (std::uint32_t i = pred.offsets[s]; i < pred.offsets[s + 1]; ++i)
      polyline.push_back(pred.positions.row(i).transpose());
    strands.push_back(polyline);
  }
  const StrandSetData far = StrandSetData::from_polylines(strands);
  expect_equal_to_all_pairs(far, base, kManyThresholds);
  expect_equal_to_all_pairs(base, far, kManyThresholds);
  // Every strand on one straight segment: a grid of a single row.
  const StrandSetData stacked =
      StrandSetData::from_polylines(std::vector<std::vector<Eigen::Vector3f>>(
          50, {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(0.001f, 0, 0)}));
  expect_equal_to_all_pairs(stacked, StrandSetData::from_polylines(lines(2, 5)), kManyThresholds);
  // Empty and point-less sets.
  const StrandSetData empty;
  const StrandSetData single = StrandSetData::from_polylines({{Eigen::Vector3f(0, 0, 0)}});
  expect_equal_to_all_pairs(empty, base, kManyThresholds);
  expect_equal_to_all_pairs(base, empty, kManyThresholds);
  expect_equal_to_all_pairs(single, single, kManyThresholds);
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
