#include "core/metrics/strand_metrics.hpp"

#include "core/metrics/resample.hpp"
#include "core/synthetic/random.hpp"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <nanoflann.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>

namespace ss {

namespace {

// Oriented points of one side, structure of arrays (x y z interleaved), unit directions.
struct Cloud {
  std::vector<float> pos;
  std::vector<float> dir;

  std::size_t size() const { return pos.size() / 3; }
  // nanoflann dataset interface.
  std::size_t kdtree_get_point_count() const { return size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return pos[3 * i + d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

struct Thresholds {
  std::vector<double> r2;        // squared radii, exact test
  std::vector<double> cos_min;   // cos(angle)
  std::vector<float> search_r2;  // slightly enlarged squared radii for the float KD-tree search
  std::uint64_t all_mask = 0;
  double max_radius = 0.0;
};

Thresholds prepare_thresholds(std::span<const MetricThreshold> thresholds) {
  if (thresholds.size() > 64)
    throw std::invalid_argument("strand_prf: at most 64 thresholds, got " +
                                std::to_string(thresholds.size()));
  Thresholds t;
  for (std::size_t k = 0; k < thresholds.size(); ++k) {
    const MetricThreshold& th = thresholds[k];
    if (!std::isfinite(th.radius_m) || th.radius_m <= 0.0)
      throw std::invalid_argument("strand_prf: threshold " + std::to_string(k) +
                                  " radius must be finite and > 0, got " +
                                  std::to_string(th.radius_m));
    if (!std::isfinite(th.angle_deg) || th.angle_deg < 0.0 || th.angle_deg > 90.0)
      throw std::invalid_argument("strand_prf: threshold " + std::to_string(k) +
                                  " angle must be in [0, 90] degrees, got " +
                                  std::to_string(th.angle_deg));
    t.r2.push_back(th.radius_m * th.radius_m);
    t.cos_min.push_back(std::cos(th.angle_deg * M_PI / 180.0));
    // The tree works in float; the margin makes its candidates a superset of the exact test,
    // which is then applied in double, so the fast and reference paths agree bit for bit.
    t.search_r2.push_back(static_cast<float>(t.r2.back() * 1.001) * 1.0001f);
    t.all_mask |= std::uint64_t{1} << k;
    t.max_radius = std::max(t.max_radius, th.radius_m);
  }
  return t;
}

// The exact pair test shared by both paths: bit k set when threshold k accepts the pair.
inline std::uint64_t pair_mask(const Cloud& a, std::size_t i, const Cloud& b, std::size_t j,
                               const Thresholds& t, std::uint64_t pending) {
  const double dx = static_cast<double>(a.pos[3 * i]) - b.pos[3 * j];
  const double dy = static_cast<double>(a.pos[3 * i + 1]) - b.pos[3 * j + 1];
  const double dz = static_cast<double>(a.pos[3 * i + 2]) - b.pos[3 * j + 2];
  const double d2 = dx * dx + dy * dy + dz * dz;
  const double c = std::abs(static_cast<double>(a.dir[3 * i]) * b.dir[3 * j] +
                            static_cast<double>(a.dir[3 * i + 1]) * b.dir[3 * j + 1] +
                            static_cast<double>(a.dir[3 * i + 2]) * b.dir[3 * j + 2]);
  std::uint64_t mask = 0;
  for (std::size_t k = 0; k < t.r2.size(); ++k)
    if ((pending >> k & 1u) && d2 <= t.r2[k] && c >= t.cos_min[k]) mask |= std::uint64_t{1} << k;
  return mask;
}

void check_set(const StrandSetData& set, const char* name) {
  if (const std::string problem = set.validate(); !problem.empty())
    throw std::invalid_argument(std::string("strand_prf: invalid ") + name +
                                " strand set: " + problem);
}

// Points of the given strands, positions multiplied by `scale`. Two parallel passes: count the
// points each strand keeps, then fill at the prefix-summed offsets, so the order is the strand
// order whatever the thread count.
Cloud extract_points(const StrandSetData& set, const std::vector<std::size_t>& strands,
                     double scale) {
  const auto segment = [&](std::uint32_t i, Eigen::RowVector3d* p, Eigen::RowVector3d* d) {
    *p = set.positions.row(i).cast<double>() * scale;
    *d = set.positions.row(i + 1).cast<double>() * scale - *p;
    return d->norm();
  };
  // A segment is kept when its endpoints differ as floats; prepare() bounds the scale so that
  // distinct floats stay distinct, with a non-zero double difference, once scaled.
  const auto distinct = [&](std::uint32_t i) {
    return set.positions.row(i) != set.positions.row(i + 1);
  };
  std::vector<std::size_t> start(strands.size() + 1, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, strands.size()), [&](const auto& range) {
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      std::size_t n = 0;
      for (std::uint32_t i = set.offsets[strands[k]]; i + 1 < set.offsets[strands[k] + 1]; ++i)
        n += distinct(i);
      start[k + 1] = n;
    }
  });
  std::partial_sum(start.begin(), start.end(), start.begin());
  Cloud cloud;
  cloud.pos.resize(3 * start.back());
  cloud.dir.resize(3 * start.back());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, strands.size()), [&](const auto& range) {
    Eigen::RowVector3d p, d;
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      std::size_t o = 3 * start[k];
      for (std::uint32_t i = set.offsets[strands[k]]; i + 1 < set.offsets[strands[k] + 1]; ++i) {
        if (!distinct(i)) continue;
        const double length = segment(i, &p, &d);
        for (int c = 0; c < 3; ++c) {
          cloud.pos[o + c] = static_cast<float>(p[c]);
          cloud.dir[o + c] = static_cast<float>(d[c] / length);
        }
        o += 3;
      }
    }
  });
  return cloud;
}

struct Prepared {
  Cloud pred;
  Cloud gt;
  Thresholds thresholds;
};

Prepared prepare(const StrandSetData& pred, const StrandSetData& gt,
                 std::span<const MetricThreshold> thresholds, const MetricOptions& options) {
  check_set(pred, "predicted");
  check_set(gt, "ground-truth");
  if (!std::isfinite(options.scale) || options.scale <= 0.0)
    throw std::invalid_argument("strand_prf: scale must be finite and > 0, got " +
                                std::to_string(options.scale));
  // Bounds that keep every scaled coordinate a finite float and every difference of distinct
  // input floats non-zero in double.
  if (options.scale < 1e-30 || options.scale > 1e30)
    throw std::invalid_argument("strand_prf: scale " + std::to_string(options.scale) +
                                " outside [1e-30, 1e30]");
  if (pred.point_count() != 0 &&
      pred.positions.cwiseAbs().maxCoeff() * options.scale > std::numeric_limits<float>::max())
    throw std::invalid_argument("strand_prf: scaled predicted positions overflow float");
  Prepared out;
  out.thresholds = prepare_thresholds(thresholds);

  StrandSetData resampled;
  const StrandSetData* truth = &gt;
  if (options.resample_gt) {
    resampled = resample_strands(gt, options.gt_points);
    truth = &resampled;
  }

  std::vector<std::size_t> pred_strands(pred.strand_count());
  std::iota(pred_strands.begin(), pred_strands.end(), std::size_t{0});
  const std::size_t wanted = truth->strand_count();
  if (options.match_strand_count && pred_strands.size() > wanted) {
    // Partial Fisher-Yates on splitmix64: the same draw on every platform for a given seed.
    synthetic::Rng rng(options.seed, 0x5354524eull);
    for (std::size_t k = 0; k < wanted; ++k) {
      const std::uint64_t left = pred_strands.size() - k;
      const auto pick =
          static_cast<std::size_t>((static_cast<unsigned __int128>(rng.next_u64()) * left) >> 64);
      std::swap(pred_strands[k], pred_strands[k + pick]);
    }
    pred_strands.resize(wanted);
    std::sort(pred_strands.begin(), pred_strands.end());
  }
  std::vector<std::size_t> gt_strands(truth->strand_count());
  std::iota(gt_strands.begin(), gt_strands.end(), std::size_t{0});

  tbb::parallel_invoke([&] { out.pred = extract_points(pred, pred_strands, options.scale); },
                       [&] { out.gt = extract_points(*truth, gt_strands, 1.0); });
  return out;
}

std::vector<PrfScore> scores_from_counts(const std::vector<std::uint64_t>& pred_matched,
                                         std::size_t pred_total,
                                         const std::vector<std::uint64_t>& gt_matched,
                                         std::size_t gt_total) {
  std::vector<PrfScore> scores(pred_matched.size());
  for (std::size_t k = 0; k < scores.size(); ++k) {
    PrfScore& s = scores[k];
    s.precision = pred_total ? static_cast<double>(pred_matched[k]) / pred_total : 0.0;
    s.recall = gt_total ? static_cast<double>(gt_matched[k]) / gt_total : 0.0;
    s.f = s.precision + s.recall > 0.0 ? 2.0 * s.precision * s.recall / (s.precision + s.recall)
                                       : 0.0;
  }
  return scores;
}

using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud, float>, Cloud, 3,
                                        std::uint32_t>;

constexpr std::size_t kNoHint = std::numeric_limits<std::size_t>::max();

// Records target point j as the latest match of every threshold in `hit`.
inline void remember(std::uint64_t hit, std::size_t j, std::vector<std::size_t>& hints) {
  for (; hit != 0; hit &= hit - 1) hints[static_cast<std::size_t>(std::countr_zero(hit))] = j;
}

// nanoflann result set that applies the exact test to each candidate, stops the search once
// every threshold matched, and shrinks the search radius to the largest still-unmatched one.
class MatchResultSet {
 public:
  MatchResultSet(const Cloud& query, std::size_t qi, const Cloud& target, const Thresholds& t,
                 std::uint64_t pending, std::vector<std::size_t>& hints)
      : query_(query), qi_(qi), target_(target), t_(t), hints_(hints), pending_(pending) {
    update_worst();
  }
  bool full() const { return true; }
  std::size_t size() const { return 0; }
  float worstDist() const { return worst_; }
  bool addPoint(float, std::uint32_t j) {
    const std::uint64_t hit = pair_mask(query_, qi_, target_, j, t_, pending_);
    if (hit == 0) return true;
    remember(hit, j, hints_);
    pending_ &= ~hit;
    if (pending_ == 0) return false;
    update_worst();
    return true;
  }
  std::uint64_t pending() const { return pending_; }

 private:
  void update_worst() {
    worst_ = 0.0f;
    for (std::size_t k = 0; k < t_.search_r2.size(); ++k)
      if (pending_ >> k & 1u) worst_ = std::max(worst_, t_.search_r2[k]);
  }

  const Cloud& query_;
  std::size_t qi_;
  const Cloud& target_;
  const Thresholds& t_;
  std::vector<std::size_t>& hints_;
  std::uint64_t pending_;
  float worst_ = 0.0f;
};

// How far around a previous match the next query looks before falling back to the tree.
constexpr std::size_t kBehind = 2;
constexpr std::size_t kAhead = 3;

// Adds, per threshold, how many of query points [begin, end) are matched in `target`.
// Consecutive points of a strand usually match consecutive points of the same target strands,
// so the neighbourhood of the previous query's match for each threshold is tried before the
// tree. Matching is existential, so the shortcut changes the cost only, never the result.
void count_range(const Cloud& query, std::size_t begin, std::size_t end, const Cloud& target,
                 const KdTree& tree, const Thresholds& t, std::vector<std::uint64_t>& counts) {
  const nanoflann::SearchParams params(0, 0.0f, false);
  std::vector<std::size_t> hints(t.r2.size(), kNoHint);
  for (std::size_t i = begin; i != end; ++i) {
    std::uint64_t pending = t.all_mask;
    for (std::size_t k = 0; k < hints.size() && pending != 0; ++k) {
      if (!(pending >> k & 1u) || hints[k] == kNoHint) continue;
      const std::size_t centre = hints[k];
      const std::size_t lo = centre >= kBehind ? centre - kBehind : 0;
      const std::size_t hi = std::min(target.size(), centre + kAhead + 1);
      for (std::size_t j = lo; j < hi && pending != 0; ++j) {
        const std::uint64_t hit = pair_mask(query, i, target, j, t, pending);
        if (hit == 0) continue;
        remember(hit, j, hints);
        pending &= ~hit;
      }
    }
    if (pending != 0) {
      MatchResultSet result(query, i, target, t, pending, hints);
      tree.findNeighbors(result, &query.pos[3 * i], params);
      pending = result.pending();
    }
    const std::uint64_t matched = t.all_mask & ~pending;
    for (std::size_t k = 0; k < counts.size(); ++k) counts[k] += matched >> k & 1u;
  }
}

std::vector<std::uint64_t> count_matched(const Cloud& query, const Cloud& target,
                                         const KdTree& tree, const Thresholds& t) {
  const std::size_t k_count = t.r2.size();
  tbb::combinable<std::vector<std::uint64_t>> local(
      [k_count] { return std::vector<std::uint64_t>(k_count, 0); });
  if (target.size() != 0)
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, query.size(), 2048),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        count_range(query, range.begin(), range.end(), target, tree, t,
                                    local.local());
                      });
  std::vector<std::uint64_t> total(k_count, 0);
  local.combine_each([&](const std::vector<std::uint64_t>& c) {
    for (std::size_t k = 0; k < k_count; ++k) total[k] += c[k];
  });
  return total;
}

// Uniform grid over `target` with cells of the largest radius, for the reference path.
class Grid {
 public:
  Grid(const Cloud& cloud, double cell) : cell_(cell) {
    const std::size_t n = cloud.size();
    order_.resize(n);
    std::iota(order_.begin(), order_.end(), std::uint32_t{0});
    std::vector<std::uint64_t> key_of(n);
    for (std::size_t i = 0; i < n; ++i) key_of[i] = key(cell_index(&cloud.pos[3 * i]));
    std::sort(order_.begin(), order_.end(), [&](std::uint32_t a, std::uint32_t b) {
      return key_of[a] != key_of[b] ? key_of[a] < key_of[b] : a < b;
    });
    keys_.resize(n);
    for (std::size_t i = 0; i < n; ++i) keys_[i] = key_of[order_[i]];
  }

  std::array<std::int64_t, 3> cell_index(const float* p) const {
    std::array<std::int64_t, 3> c{};
    for (int d = 0; d < 3; ++d) {
      const double v = std::floor(p[d] / cell_);
      if (std::abs(v) >= kHalf - 2)
        throw std::invalid_argument("strand_prf_bruteforce: coordinate " + std::to_string(p[d]) +
                                    " too far from the origin for the reference grid");
      c[d] = static_cast<std::int64_t>(v);
    }
    return c;
  }
  static std::uint64_t key(const std::array<std::int64_t, 3>& c) {
    return static_cast<std::uint64_t>(c[0] + kHalf) << 42 |
           static_cast<std::uint64_t>(c[1] + kHalf) << 21 |
           static_cast<std::uint64_t>(c[2] + kHalf);
  }
  // Calls f(j) for every point j in cell c.
  template <class F>
  void for_cell(const std::array<std::int64_t, 3>& c, F&& f) const {
    const std::uint64_t k = key(c);
    auto [lo, hi] = std::equal_range(keys_.begin(), keys_.end(), k);
    for (auto it = lo; it != hi; ++it) f(order_[static_cast<std::size_t>(it - keys_.begin())]);
  }

 private:
  static constexpr std::int64_t kHalf = std::int64_t{1} << 20;
  double cell_;
  std::vector<std::uint32_t> order_;
  std::vector<std::uint64_t> keys_;
};

std::vector<std::uint64_t> count_matched_bruteforce(const Cloud& query, const Cloud& target,
                                                    const Thresholds& t) {
  std::vector<std::uint64_t> counts(t.r2.size(), 0);
  if (target.size() == 0) return counts;
  const Grid grid(target, t.max_radius);
  for (std::size_t i = 0; i < query.size(); ++i) {
    const auto c = grid.cell_index(&query.pos[3 * i]);
    std::uint64_t matched = 0;
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz)
          grid.for_cell({c[0] + dx, c[1] + dy, c[2] + dz}, [&](std::uint32_t j) {
            matched |= pair_mask(query, i, target, j, t, t.all_mask);
          });
    for (std::size_t k = 0; k < counts.size(); ++k) counts[k] += matched >> k & 1u;
  }
  return counts;
}

}  // namespace

std::vector<PrfScore> strand_prf(const StrandSetData& pred, const StrandSetData& gt,
                                 std::span<const MetricThreshold> thresholds,
                                 const MetricOptions& options) {
  const Prepared p = prepare(pred, gt, thresholds, options);
  const nanoflann::KDTreeSingleIndexAdaptorParams params(
      64, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex);
  KdTree pred_tree(3, p.pred, params);
  KdTree gt_tree(3, p.gt, params);
  tbb::parallel_invoke([&] { pred_tree.buildIndex(); }, [&] { gt_tree.buildIndex(); });
  const auto pred_matched = count_matched(p.pred, p.gt, gt_tree, p.thresholds);
  const auto gt_matched = count_matched(p.gt, p.pred, pred_tree, p.thresholds);
  return scores_from_counts(pred_matched, p.pred.size(), gt_matched, p.gt.size());
}

std::vector<PrfScore> strand_prf_bruteforce(const StrandSetData& pred, const StrandSetData& gt,
                                            std::span<const MetricThreshold> thresholds,
                                            const MetricOptions& options) {
  const Prepared p = prepare(pred, gt, thresholds, options);
  const auto pred_matched = count_matched_bruteforce(p.pred, p.gt, p.thresholds);
  const auto gt_matched = count_matched_bruteforce(p.gt, p.pred, p.thresholds);
  return scores_from_counts(pred_matched, p.pred.size(), gt_matched, p.gt.size());
}

nlohmann::json prf_table_json(const std::vector<PrfScore>& scores,
                              std::span<const MetricThreshold> thresholds) {
  if (scores.size() != thresholds.size())
    throw std::invalid_argument("prf_table_json: " + std::to_string(scores.size()) +
                                " scores for " + std::to_string(thresholds.size()) + " thresholds");
  nlohmann::json table = nlohmann::json::object();
  for (std::size_t k = 0; k < scores.size(); ++k) {
    char key[64];
    std::snprintf(key, sizeof key, "%g/%g", thresholds[k].radius_m * 1000.0,
                  thresholds[k].angle_deg);
    table[key] = {{"precision", 100.0 * scores[k].precision},
                  {"recall", 100.0 * scores[k].recall},
                  {"f", 100.0 * scores[k].f}};
  }
  return table;
}

}  // namespace ss
