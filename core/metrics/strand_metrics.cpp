#include "core/metrics/strand_metrics.hpp"

#include "core/memory/huge_pages.hpp"
#include "core/metrics/resample.hpp"
#include "core/synthetic/random.hpp"

#include <immintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>

namespace ss {

namespace {

// An uninitialised array of n values, advised onto huge pages before its first touch: the
// buffers here are tens of megabytes, and faulting them in 4 KiB at a time costs more than the
// work done on them on a virtual machine.
template <class T>
std::unique_ptr<T[]> fresh_array(std::size_t n) {
  std::unique_ptr<T[]> a(new T[n]);
  advise_huge_pages(a.get(), n * sizeof(T));
  return a;
}

// Oriented points of one side, structure of arrays (x y z interleaved), unit directions.
struct Cloud {
  std::unique_ptr<float[]> pos;  // left uninitialised until filled: these are large
  std::unique_ptr<float[]> dir;
  std::size_t count = 0;

  std::size_t size() const { return count; }
};

struct Thresholds {
  std::vector<double> r2;       // squared radii, exact test
  std::vector<double> cos_min;  // cos(angle)
  std::uint64_t all_mask = 0;
  bool float_filter = true;  // radii where float squared distances neither underflow nor overflow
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
    t.float_filter = t.float_filter && th.radius_m >= 1e-15 && th.radius_m <= 1e15;
    t.all_mask |= std::uint64_t{1} << k;
    t.max_radius = std::max(t.max_radius, th.radius_m);
  }
  return t;
}

// The exact pair test shared by both paths: bit k set when threshold k accepts the pair of
// points at a and b with unit directions da and db, computed in double from the floats.
inline std::uint64_t pair_mask(const float* a, const float* da, const float* b, const float* db,
                               const Thresholds& t, std::uint64_t pending) {
  const double dx = static_cast<double>(a[0]) - b[0];
  const double dy = static_cast<double>(a[1]) - b[1];
  const double dz = static_cast<double>(a[2]) - b[2];
  const double d2 = dx * dx + dy * dy + dz * dz;
  const double c =
      std::abs(static_cast<double>(da[0]) * db[0] + static_cast<double>(da[1]) * db[1] +
               static_cast<double>(da[2]) * db[2]);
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

// The points of one side before extraction: the strands taken from a set, the scale applied to
// their positions, and where each strand's points start in point order (strand order).
struct PointSource {
  const StrandSetData* set = nullptr;
  std::vector<std::size_t> strands;
  double scale = 1.0;
  std::vector<std::size_t> start;  // strands.size() + 1 prefix sums of the points kept

  std::size_t size() const { return start.back(); }
  // A segment is kept when its endpoints differ as floats; prepare() bounds the scale so that
  // distinct floats stay distinct, with a non-zero double difference, once scaled.
  bool kept(std::uint32_t i) const { return set->positions.row(i) != set->positions.row(i + 1); }
  // Calls f(point, vertex) for every point of strands [begin, end): its index in point order and
  // the set's vertex it starts at.
  template <class F>
  void for_each(std::size_t begin, std::size_t end, F&& f) const {
    for (std::size_t k = begin; k != end; ++k) {
      std::size_t o = start[k];
      for (std::uint32_t i = set->offsets[strands[k]]; i + 1 < set->offsets[strands[k] + 1]; ++i)
        if (kept(i)) f(o++, i);
    }
  }
  // The position of the point at vertex i, scaled, as a float.
  void position(std::uint32_t i, float* p) const {
    for (int c = 0; c < 3; ++c)
      p[c] = static_cast<float>(static_cast<double>(set->positions(i, c)) * scale);
  }
  // The position and unit direction of the point at vertex i, computed in double then rounded:
  // the values both paths compare.
  void oriented(std::uint32_t i, float* p, float* d) const {
    const Eigen::RowVector3d a = set->positions.row(i).cast<double>() * scale;
    const Eigen::RowVector3d b = set->positions.row(i + 1).cast<double>() * scale - a;
    const double length = b.norm();
    for (int c = 0; c < 3; ++c) {
      p[c] = static_cast<float>(a[c]);
      d[c] = static_cast<float>(b[c] / length);
    }
  }
};

// Counts the points each strand keeps (in parallel), so that point order is strand order
// whatever the thread count.
PointSource point_source(const StrandSetData& set, std::vector<std::size_t> strands, double scale) {
  PointSource src{&set, std::move(strands), scale, {}};
  src.start.assign(src.strands.size() + 1, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, src.strands.size()), [&](const auto& range) {
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      std::size_t n = 0;
      const std::size_t s = src.strands[k];
      for (std::uint32_t i = set.offsets[s]; i + 1 < set.offsets[s + 1]; ++i) n += src.kept(i);
      src.start[k + 1] = n;
    }
  });
  std::partial_sum(src.start.begin(), src.start.end(), src.start.begin());
  return src;
}

// The points of a source in point order, for the reference path.
Cloud extract_points(const PointSource& src) {
  Cloud cloud;
  cloud.count = src.size();
  cloud.pos = fresh_array<float>(3 * cloud.count);
  cloud.dir = fresh_array<float>(3 * cloud.count);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, src.strands.size()), [&](const auto& r) {
    src.for_each(r.begin(), r.end(), [&](std::size_t o, std::uint32_t i) {
      src.oriented(i, &cloud.pos[3 * o], &cloud.dir[3 * o]);
    });
  });
  return cloud;
}

struct Prepared {
  std::unique_ptr<StrandSetData> resampled;  // the resampled ground truth, when resampling
  PointSource pred;
  PointSource gt;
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

  const StrandSetData* truth = &gt;
  if (options.resample_gt) {
    out.resampled = std::make_unique<StrandSetData>(resample_strands(gt, options.gt_points));
    truth = out.resampled.get();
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

  tbb::parallel_invoke(
      [&] { out.pred = point_source(pred, std::move(pred_strands), options.scale); },
      [&] { out.gt = point_source(*truth, std::move(gt_strands), 1.0); });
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

// Grid cells per largest radius: smaller cells fit the scanned rows closer to the ball of a
// query, at the cost of more rows to visit. On the imperfect 50k benchmark pair one cell per
// radius took the least CPU time (2: 10% more, 0.75: 7% more), the row setup outweighing the
// extra candidates.
constexpr double kCellsPerRadius = 1.0;

constexpr std::size_t kNoHint = std::numeric_limits<std::size_t>::max();

// Records target point j as the latest match of every threshold in `hit`.
inline void remember(std::uint64_t hit, std::size_t j, std::vector<std::size_t>& hints) {
  for (; hit != 0; hit &= hit - 1) hints[static_cast<std::size_t>(std::countr_zero(hit))] = j;
}

// The target points sorted by the cell of a uniform grid, as structure of arrays, so that a
// query scans a few contiguous runs of points: the rows of x-cells crossing the ball around it.
// Within a cell the points keep their order. The arrays hold kLanes - 1 more entries (NaN, never
// passing a test) so that runs can be scanned in whole vectors.
constexpr std::uint32_t kLanes = 4;

class CellGrid {
 public:
  CellGrid(const PointSource& src, double min_cell) {
    const std::size_t n = src.size();
    size_ = n;
    const tbb::blocked_range<std::size_t> strands(0, src.strands.size());
    size_grid(src, min_cell);
    // The cell of every point, then a counting sort: the ends of the cells, filled backwards,
    // which leaves their starts; cell_of becomes each point's place in sorted order.
    const std::unique_ptr<std::uint32_t[]> cell_of = fresh_array<std::uint32_t>(n);
    tbb::parallel_for(strands, [&](const auto& r) {
      src.for_each(r.begin(), r.end(), [&](std::size_t o, std::uint32_t i) {
        float p[3];
        src.position(i, p);
        cell_of[o] = static_cast<std::uint32_t>(
            linear(axis_cell(0, p[0]), axis_cell(1, p[1]), axis_cell(2, p[2])));
      });
    });
    const std::size_t cells = static_cast<std::size_t>(n_[0]) * n_[1] * n_[2];
    start_ = fresh_array<std::uint32_t>(cells + 1);
    std::fill_n(start_.get(), cells + 1, 0u);
    for (std::size_t i = 0; i < n; ++i) ++start_[cell_of[i]];
    std::partial_sum(start_.get(), start_.get() + cells + 1, start_.get());
    for (std::size_t i = n; i-- > 0;) cell_of[i] = --start_[cell_of[i]];
    for (int d = 0; d < 3; ++d) {
      pos_[d] = fresh_array<float>(n + kLanes - 1);
      dir_[d] = fresh_array<float>(n + kLanes - 1);
      std::fill_n(&pos_[d][n], kLanes - 1, std::numeric_limits<float>::quiet_NaN());
      std::fill_n(&dir_[d][n], kLanes - 1, std::numeric_limits<float>::quiet_NaN());
    }
    tbb::parallel_for(strands, [&](const auto& r) {
      src.for_each(r.begin(), r.end(), [&](std::size_t o, std::uint32_t i) {
        float p[3], d[3];
        src.oriented(i, p, d);
        for (int c = 0; c < 3; ++c) {
          pos_[c][cell_of[o]] = p[c];
          dir_[c][cell_of[o]] = d[c];
        }
      });
    });
  }

  std::size_t size() const { return size_; }
  double origin(int axis) const { return origin_[axis]; }
  double cell() const { return cell_; }
  double inv_cell() const { return inv_cell_; }
  int cells(int axis) const { return n_[axis]; }
  // Sorted points of x-cells [x0, x1] of row (y, z).
  std::uint32_t row_begin(int x0, int y, int z) const { return start_[linear(x0, y, z)]; }
  std::uint32_t row_end(int x1, int y, int z) const { return start_[linear(x1, y, z) + 1]; }
  const float* pos(int axis) const { return pos_[axis].get(); }
  const float* dir(int axis) const { return dir_[axis].get(); }

 private:
  // Bounding box origin and cell size; cells grow when the box would need too many, so any
  // input works (only more slowly).
  void size_grid(const PointSource& src, double min_cell) {
    if (src.size() == 0) {
      n_ = {1, 1, 1};
      return;
    }
    using Box = std::array<double, 6>;  // min x y z, max x y z
    const double inf = std::numeric_limits<double>::infinity();
    tbb::combinable<Box> boxes([inf] { return Box{inf, inf, inf, -inf, -inf, -inf}; });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, src.strands.size()), [&](const auto& r) {
      Box& b = boxes.local();
      src.for_each(r.begin(), r.end(), [&](std::size_t, std::uint32_t i) {
        float p[3];
        src.position(i, p);
        for (int d = 0; d < 3; ++d) {
          b[d] = std::min(b[d], static_cast<double>(p[d]));
          b[3 + d] = std::max(b[3 + d], static_cast<double>(p[d]));
        }
      });
    });
    const Box box = boxes.combine([](const Box& a, const Box& b) {
      Box c;
      for (int d = 0; d < 3; ++d) {
        c[d] = std::min(a[d], b[d]);
        c[3 + d] = std::max(a[3 + d], b[3 + d]);
      }
      return c;
    });
    std::array<double, 3> hi{};
    for (int d = 0; d < 3; ++d) {
      origin_[d] = box[d];
      hi[d] = box[3 + d];
    }
    const double max_cells = std::max(double{1 << 22}, 2.0 * static_cast<double>(src.size()));
    double cell = min_cell;
    for (;;) {
      double total = 1.0;
      for (int d = 0; d < 3; ++d) total *= std::floor((hi[d] - origin_[d]) / cell) + 1.0;
      if (total <= max_cells) break;
      cell *= std::max(1.01, std::cbrt(total / max_cells));
    }
    cell_ = cell;
    inv_cell_ = 1.0 / cell;
    for (int d = 0; d < 3; ++d)
      n_[d] = static_cast<int>(std::floor((hi[d] - origin_[d]) * inv_cell_)) + 1;
  }
  // The cell of a coordinate: monotonic in v, which is what the searches rely on.
  int axis_cell(int axis, float v) const {
    const double f = std::floor((static_cast<double>(v) - origin_[axis]) * inv_cell_);
    return std::clamp(static_cast<int>(f), 0, n_[axis] - 1);
  }
  std::size_t linear(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * n_[1] + y) * n_[0] + x;
  }

  std::array<double, 3> origin_{};
  double cell_ = 1.0, inv_cell_ = 1.0;
  std::array<int, 3> n_{};
  std::unique_ptr<std::uint32_t[]> start_;  // first sorted point of each cell, then the total
  std::size_t size_ = 0;
  std::array<std::unique_ptr<float[]>, 3> pos_, dir_;  // sorted, then kLanes - 1 NaN
};

typedef float F4 __attribute__((vector_size(16)));
typedef std::int32_t I4 __attribute__((vector_size(16)));

inline F4 load4(const float* p) {
  F4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// One query's search: the point, its pending thresholds, their widest test and where the
// query lies in the grid.
class GridSearch {
 public:
  GridSearch(const CellGrid& g, const float* q, const float* u, const Thresholds& t,
             std::vector<std::size_t>& hints)
      : g_(g), q_(q), u_(u), t_(t), hints_(hints), pending_(t.all_mask) {
    for (int d = 0; d < 3; ++d) {
      q4_[d] = F4{} + q[d];
      u4_[d] = F4{} + u[d];
      cell_pos_[d] = (static_cast<double>(q[d]) - g.origin(d)) * g.inv_cell();
      // Rounding of the cell position and of the query box, in cells: far above the float
      // test's error, far below a cell.
      slack_[d] = 1e-9 + 1e-13 * (std::abs(cell_pos_[d]) + std::abs(g.origin(d)) * g.inv_cell());
    }
    widen();
  }

  // Runs the search; returns the thresholds left unmatched. Rows of x-cells are visited over the
  // (y, z) box of the widest pending radius; a row is skipped when its cells lie farther than
  // that radius from the query in (y, z), otherwise scanned over the x-cells the remaining
  // distance allows. The radius shrinks as thresholds match.
  std::uint64_t run() {
    if (hinted()) return 0;
    int y0, y1, z0, z1;
    if (!cells(1, radius_cells_, &y0, &y1) || !cells(2, radius_cells_, &z0, &z1)) return pending_;
    const int yc = std::clamp(static_cast<int>(cell_pos_[1]), y0, y1);
    const int zc = std::clamp(static_cast<int>(cell_pos_[2]), z0, z1);
    for (int kz = 0; kz <= 2 * (z1 - z0); ++kz) {
      const int z = outward(zc, kz);
      if (z < z0 || z > z1) continue;
      const double gz = gap(2, z);
      for (int ky = 0; ky <= 2 * (y1 - y0); ++ky) {
        const int y = outward(yc, ky);
        if (y < y0 || y > y1) continue;
        const double gy = gap(1, y);
        const double left = radius_cells_ * radius_cells_ - gy * gy - gz * gz;
        int x0, x1;
        if (left < 0.0 || !cells(0, std::sqrt(left), &x0, &x1)) continue;
        if (scan(g_.row_begin(x0, y, z), g_.row_end(x1, y, z))) return 0;
      }
    }
    return pending_;
  }

 private:
  // The k-th cell from c going outwards: c, c - 1, c + 1, c - 2, ... The query's own row comes
  // first, where a match is likeliest.
  static int outward(int c, int k) { return k % 2 ? c - (k + 1) / 2 : c + k / 2; }
  // Consecutive queries lie close together, so the points around the previous query's match for
  // each threshold are tried first; true when that matched everything. Matching is existential,
  // so this changes the cost only, never the result.
  bool hinted() {
    for (std::size_t k = 0; k < hints_.size(); ++k) {
      if (!(pending_ >> k & 1u) || hints_[k] == kNoHint) continue;
      const std::uint32_t h = static_cast<std::uint32_t>(hints_[k]);
      if (scan(h >= kLanes ? h - kLanes : 0, std::min<std::uint32_t>(g_.size(), h + kLanes)))
        return true;
    }
    return false;
  }
  // The loosest pending test, widened for the float filter: its float distance has a relative
  // error near 1e-7 and its float cosine an absolute one near 1e-7.
  void widen() {
    double r2 = 0.0, c = 1.0;
    for (std::size_t k = 0; k < t_.r2.size(); ++k)
      if (pending_ >> k & 1u) {
        r2 = std::max(r2, t_.r2[k]);
        c = std::min(c, t_.cos_min[k]);
      }
    radius_cells_ = std::sqrt(r2) * g_.inv_cell() * (1.0 + 1e-9);
    r2_ = F4{} + (t_.float_filter ? static_cast<float>(r2 * 1.0001)
                                  : std::numeric_limits<float>::infinity());
    cos_min_ = F4{} + (t_.float_filter ? static_cast<float>(c - 1e-5) : -1.0f);
  }
  // Cells [*lo, *hi] of `axis` within `half` cells of the query; false when none is.
  bool cells(int axis, double half, int* lo, int* hi) const {
    const double a = cell_pos_[axis] - half - slack_[axis];
    const double b = cell_pos_[axis] + half + slack_[axis];
    if (b < 0.0 || a >= g_.cells(axis)) return false;
    *lo = a <= 0.0 ? 0 : static_cast<int>(a);  // floor, a > 0
    *hi = b >= g_.cells(axis) ? g_.cells(axis) - 1 : static_cast<int>(b);
    return true;
  }
  // Distance in cells from the query to cell c of `axis`, 0 inside it (less the slack).
  double gap(int axis, int c) const {
    return std::max(
        {0.0, c - cell_pos_[axis] - slack_[axis], cell_pos_[axis] - (c + 1) - slack_[axis]});
  }
  // Bit k set when sorted point j + k may pass the widest pending test (float filter).
  unsigned filter(std::uint32_t j) const {
    const F4 ex = load4(g_.pos(0) + j) - q4_[0];
    const F4 ey = load4(g_.pos(1) + j) - q4_[1];
    const F4 ez = load4(g_.pos(2) + j) - q4_[2];
    const F4 dot = u4_[0] * load4(g_.dir(0) + j) + u4_[1] * load4(g_.dir(1) + j) +
                   u4_[2] * load4(g_.dir(2) + j);
    const F4 c = reinterpret_cast<F4>(reinterpret_cast<I4>(dot) & 0x7fffffff);
    const I4 pass = (ex * ex + ey * ey + ez * ez <= r2_) & (c >= cos_min_);
    return static_cast<unsigned>(_mm_movemask_ps(reinterpret_cast<__m128>(pass)));
  }
  // Exact test of sorted point j; true when nothing is pending any more.
  bool test(std::uint32_t j) {
    const float p[3] = {g_.pos(0)[j], g_.pos(1)[j], g_.pos(2)[j]};
    const float d[3] = {g_.dir(0)[j], g_.dir(1)[j], g_.dir(2)[j]};
    const std::uint64_t hit = pair_mask(q_, u_, p, d, t_, pending_);
    if (hit == 0) return false;
    remember(hit, j, hints_);
    pending_ &= ~hit;
    if (pending_ == 0) return true;
    widen();
    return false;
  }
  // Filters and tests the sorted points [begin, end) in whole vectors from an aligned start:
  // the few extra points read are real points (or NaN padding), and a match is a match
  // wherever it comes from. True when nothing is pending any more.
  bool scan(std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t j = begin & ~(kLanes - 1); j < end; j += kLanes)
      for (unsigned bits = filter(j); bits != 0; bits &= bits - 1)
        if (test(j + static_cast<std::uint32_t>(std::countr_zero(bits)))) return true;
    return false;
  }

  const CellGrid& g_;
  const float* q_;
  const float* u_;
  const Thresholds& t_;
  std::vector<std::size_t>& hints_;
  std::uint64_t pending_;
  double cell_pos_[3], slack_[3];
  double radius_cells_ = 0.0;  // widest pending radius in cells, with margin
  F4 q4_[3], u4_[3], r2_, cos_min_;
};

// Adds, per threshold, how many of the query points sorted [begin, end) in `query` (the cell
// order of their own grid, so that consecutive queries scan the same rows of `grid`, which then
// stay in cache) are matched in `grid`. Matching is existential, so the order does not change
// the result.
void count_range(const CellGrid& query, std::size_t begin, std::size_t end, const CellGrid& grid,
                 const Thresholds& t, std::vector<std::uint64_t>& counts) {
  std::vector<std::size_t> hints(t.r2.size(), kNoHint);
  for (std::size_t i = begin; i != end; ++i) {
    const float q[3] = {query.pos(0)[i], query.pos(1)[i], query.pos(2)[i]};
    const float u[3] = {query.dir(0)[i], query.dir(1)[i], query.dir(2)[i]};
    const std::uint64_t matched = t.all_mask & ~GridSearch(grid, q, u, t, hints).run();
    for (std::size_t k = 0; k < counts.size(); ++k) counts[k] += matched >> k & 1u;
  }
}

std::vector<std::uint64_t> count_matched(const CellGrid& query, const CellGrid& grid,
                                         const Thresholds& t) {
  const std::size_t k_count = t.r2.size();
  tbb::combinable<std::vector<std::uint64_t>> local(
      [k_count] { return std::vector<std::uint64_t>(k_count, 0); });
  if (grid.size() != 0)
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, query.size(), 2048),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        count_range(query, range.begin(), range.end(), grid, t, local.local());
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
            matched |= pair_mask(&query.pos[3 * i], &query.dir[3 * i], &target.pos[3 * j],
                                 &target.dir[3 * j], t, t.all_mask);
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
  std::unique_ptr<CellGrid> pred_grid, gt_grid;
  const double cell =
      p.thresholds.max_radius > 0.0 ? p.thresholds.max_radius / kCellsPerRadius : 1.0;
  tbb::parallel_invoke([&] { pred_grid = std::make_unique<CellGrid>(p.pred, cell); },
                       [&] { gt_grid = std::make_unique<CellGrid>(p.gt, cell); });
  const auto pred_matched = count_matched(*pred_grid, *gt_grid, p.thresholds);
  const auto gt_matched = count_matched(*gt_grid, *pred_grid, p.thresholds);
  return scores_from_counts(pred_matched, p.pred.size(), gt_matched, p.gt.size());
}

std::vector<PrfScore> strand_prf_bruteforce(const StrandSetData& pred, const StrandSetData& gt,
                                            std::span<const MetricThreshold> thresholds,
                                            const MetricOptions& options) {
  const Prepared p = prepare(pred, gt, thresholds, options);
  const Cloud pred_points = extract_points(p.pred), gt_points = extract_points(p.gt);
  const auto pred_matched = count_matched_bruteforce(pred_points, gt_points, p.thresholds);
  const auto gt_matched = count_matched_bruteforce(gt_points, pred_points, p.thresholds);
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
