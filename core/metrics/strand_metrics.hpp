#pragma once
// Point-wise precision / recall / F-score between a predicted and a ground-truth strand set
// (reference README §2). Every strand vertex except the tip is a point carrying the unsigned
// direction of its outgoing segment; points of zero-length segments are skipped. A point of one
// set is matched when some point of the other set lies within radius_m (inclusive) and the
// absolute cosine between their directions is >= cos(angle_deg).
#include "core/scene/strand_set.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace ss {

struct PrfScore {
  double precision = 0.0;  // matched predicted points / all predicted points, in [0, 1]
  double recall = 0.0;     // matched ground-truth points / all ground-truth points, in [0, 1]
  double f = 0.0;          // 2PR / (P + R), 0 when P + R == 0
};

struct MetricThreshold {
  double radius_m = 0.0;   // metres, > 0
  double angle_deg = 0.0;  // degrees, in [0, 90]
};

// (2 mm, 20°), (3 mm, 30°), (4 mm, 40°).
inline constexpr std::array<MetricThreshold, 3> kDefaultMetricThresholds = {
    {{0.002, 20.0}, {0.003, 30.0}, {0.004, 40.0}}};

struct MetricOptions {
  bool resample_gt = true;         // resample ground truth to gt_points per strand first
  std::uint32_t gt_points = 100;   // points per ground-truth strand when resampling
  bool match_strand_count = true;  // subsample the prediction to the ground truth's strand count
  std::uint64_t seed = 1;          // seed of that subsampling
  double scale = 1.0;              // factor applied to predicted positions (e.g. to metres)
};

// One score per threshold, in the order given. The protocol: ground truth is resampled
// (resample_strands, so strands of < 2 points or zero length are dropped) when
// options.resample_gt; then, when options.match_strand_count and the prediction has more strands
// than the ground truth, that many predicted strands are drawn without replacement (seeded,
// deterministic for a given seed); then predicted positions are multiplied by options.scale.
// A set without points scores 0 on its side (precision for the prediction, recall for the
// ground truth). A uniform grid per side (cells of the largest radius, points sorted by cell),
// queried in cell order with early exit per threshold, multithreaded; the result equals
// strand_prf_bruteforce exactly.
// Throws std::invalid_argument for an invalid or non-finite strand set, a non-finite or
// non-positive scale, gt_points < 2 when resampling, or a threshold outside the ranges above.
std::vector<PrfScore> strand_prf(
    const StrandSetData& pred, const StrandSetData& gt,
    std::span<const MetricThreshold> thresholds = kDefaultMetricThresholds,
    const MetricOptions& options = {});

// The same scores by a single-threaded uniform grid (cell = largest radius) testing every point
// of the 27 neighbouring cells without early exit. The reference the fast version is checked
// against; slow on large sets.
std::vector<PrfScore> strand_prf_bruteforce(
    const StrandSetData& pred, const StrandSetData& gt,
    std::span<const MetricThreshold> thresholds = kDefaultMetricThresholds,
    const MetricOptions& options = {});

// {"2/20": {"precision": .., "recall": .., "f": ..}, ...} in percent, keyed by radius in
// millimetres and angle in degrees (%g). Throws std::invalid_argument when the sizes differ.
nlohmann::json prf_table_json(
    const std::vector<PrfScore>& scores,
    std::span<const MetricThreshold> thresholds = kDefaultMetricThresholds);

}  // namespace ss
