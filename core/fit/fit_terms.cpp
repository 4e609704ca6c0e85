#include "core/fit/fit_terms.hpp"

#include "core/fit/fit_view_index.hpp"
#include "core/simd/simd_level.hpp"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace ss::fit {

namespace {

void check_points(const Points& points, int L, const char* who) {
  if (L < 2 || points.rows() % L != 0)
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(points.rows()) +
                                " points do not make strands of " + std::to_string(L));
}

// Trilinear interpolation of the grid in double (ScalarGrid::sample is float, too coarse for the
// steps Adam takes late in a fit), points clamped to the box, with the gradient of the
// interpolant (zero along clamped axes).
double sample_grid(const geom::ScalarGrid& g, const Eigen::Vector3d& p, Eigen::Vector3d* grad) {
  const int n[3] = {g.nx, g.ny, g.nz};
  int i0[3];
  double a[3];
  bool inside[3];
  for (int k = 0; k < 3; ++k) {
    const double x = (p[k] - g.origin[k]) / g.spacing;
    const double c = std::clamp(x, 0.0, n[k] - 1.0);
    inside[k] = x > 0 && x < n[k] - 1.0;
    i0[k] = std::min(static_cast<int>(c), n[k] - 2);
    a[k] = c - i0[k];
  }
  double v[2][2][2];
  const float* base = g.values.get() + g.index(i0[0], i0[1], i0[2]);
  const std::size_t sy = static_cast<std::size_t>(g.nx), sz = sy * static_cast<std::size_t>(g.ny);
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) v[dz][dy][dx] = base[dx + dy * sy + dz * sz];
  const auto lerp = [](double u, double w, double t) { return u + (w - u) * t; };
  double x00 = lerp(v[0][0][0], v[0][0][1], a[0]), x10 = lerp(v[0][1][0], v[0][1][1], a[0]);
  double x01 = lerp(v[1][0][0], v[1][0][1], a[0]), x11 = lerp(v[1][1][0], v[1][1][1], a[0]);
  const double y0 = lerp(x00, x10, a[1]), y1 = lerp(x01, x11, a[1]);
  if (grad) {
    const double dx0 = lerp(v[0][0][1] - v[0][0][0], v[0][1][1] - v[0][1][0], a[1]);
    const double dx1 = lerp(v[1][0][1] - v[1][0][0], v[1][1][1] - v[1][1][0], a[1]);
    (*grad)[0] = inside[0] ? lerp(dx0, dx1, a[2]) / g.spacing : 0.0;
    (*grad)[1] = inside[1] ? lerp(x10 - x00, x11 - x01, a[2]) / g.spacing : 0.0;
    (*grad)[2] = inside[2] ? (y1 - y0) / g.spacing : 0.0;
  }
  return lerp(y0, y1, a[2]);
}

std::vector<int> view_list(const FitProblem& problem, ViewSubset subset, const char* who) {
  std::vector<int> views;
  if (subset.empty()) {
    for (std::size_t v = 0; v < problem.views.size(); ++v) views.push_back(static_cast<int>(v));
    return views;
  }
  for (int v : subset) {
    if (v < 0 || static_cast<std::size_t>(v) >= problem.views.size())
      throw std::invalid_argument(std::string(who) + ": view index " + std::to_string(v) +
                                  " outside [0, " + std::to_string(problem.views.size()) + ")");
    views.push_back(v);
  }
  return views;
}

double ordered_sum(const std::vector<double>& parts) {
  double total = 0;
  for (double v : parts) total += v;
  return total;
}

}  // namespace

namespace {

// One view as the image kernel reads it.
struct ImageView {
  double r[9];  // world to camera, row-major
  double t[3];
  double fx, fy, cx, cy;
  int width, height;
  double tolerance;
  double mask_k2;               // (mask_depth / (f ℓ))^2
  double mask_gradient;         // scale * norm * 2 k^2
  double orientation_gradient;  // scale * norm
  const FitViewTile* tiles;
  int tiles_x;
  const std::uint32_t* mask_open_sums;  // FitViewIndex's summed-area tables
  const std::uint32_t* weighted_sums;
  const std::uint32_t* silhouette_open_sums;
  const float* block_max_depth;
  int blocks_x;
  const OrientationSample* samples;
  const float* mask_distance;
  const float* silhouette_distance;
  const float* depth;  // never null: one +inf when the view has no buffer
  int depth_width, depth_height;
  double inv_depth_step;
};

struct ImageJob {
  const Points* points = nullptr;
  int L = 0;
  const Eigen::Index* order = nullptr;  // the strands in the order they are evaluated
  std::vector<ImageView> views;
  bool orientation = false, mask = false;
  Points* gradient = nullptr;
  double* part_o = nullptr;  // per-strand sums
  double* part_m = nullptr;
  const std::atomic<bool>* cancel = nullptr;
  std::atomic<bool>* stopped = nullptr;
};

// Per-strand work arrays of the kernel, padded for whole vectors.
struct ImageScratch {
  std::vector<double> u, v, z, iz, gu, gv, su, sv;
  std::vector<std::uint8_t> mask_chunk, weighted_chunk;  // per chunk of points: term has reads
  std::vector<int> sample_at;                            // per segment: its orientation sample
  std::vector<std::uint8_t> group_has;                   // per group of lanes: some sample
  explicit ImageScratch(int n)
      : u(n),
        v(n),
        z(n),
        iz(n),
        gu(n, 0.0),
        gv(n, 0.0),
        su(n, 0.0),
        sv(n, 0.0),
        mask_chunk(n),
        weighted_chunk(n),
        sample_at(n),
        group_has(n) {}
};

// Strands per block: every view is evaluated for a block before the next, with its points and
// gradients in cache (64 strands: ~320 KB of scratch, within the L2 of current cores).
constexpr Eigen::Index kImageBlock = 64;

static_assert(sizeof(FitViewTile) == 16 && offsetof(FitViewTile, first) == 8 &&
                  offsetof(FitViewTile, flags) == 12,
              "the kernels read tiles as 32- and 64-bit words");
static_assert(sizeof(OrientationSample) == 12, "the kernels read samples as floats");

namespace isa_base {
#define SS_SIMD_BYTES 16
#define SS_SIMD_FMA 0
#include "core/simd/lanes.inl"
// (the kernels use the lanes above)
#include "core/fit/image_kernel.inl"
#undef SS_SIMD_FMA
#undef SS_SIMD_BYTES
}  // namespace isa_base

#if defined(__x86_64__)
#pragma GCC push_options
#pragma GCC target("avx2,fma")
namespace isa_avx2 {
#define SS_SIMD_BYTES 32
#define SS_SIMD_FMA 1
#include "core/simd/lanes.inl"
// (the kernels use the lanes above)
#include "core/fit/image_kernel.inl"
#undef SS_SIMD_FMA
#undef SS_SIMD_BYTES
}  // namespace isa_avx2
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq,avx512bw,avx512vl,fma")
namespace isa_avx512 {
#define SS_SIMD_BYTES 64
#define SS_SIMD_FMA 1
#include "core/simd/lanes.inl"
// (the kernels use the lanes above)
#include "core/fit/image_kernel.inl"
#undef SS_SIMD_FMA
#undef SS_SIMD_BYTES
}  // namespace isa_avx512
#pragma GCC pop_options
#define SS_FIT_HAVE_X86_KERNELS 1
#endif

using RangeKernel = void (*)(const ImageJob&, Eigen::Index, Eigen::Index);

RangeKernel range_kernel(SimdLevel wanted) {
#ifdef SS_FIT_HAVE_X86_KERNELS
  const SimdLevel level = effective_simd_level(wanted);
  if (level >= SimdLevel::Avx512) return isa_avx512::image_range;
  if (level >= SimdLevel::Avx2) return isa_avx2::image_range;
#else
  (void)wanted;
#endif
  return isa_base::image_range;
}

void check_view_planes(const FitView& view, int vi, bool orientation, bool mask, const char* who) {
  const std::size_t n =
      static_cast<std::size_t>(std::max(view.width, 0)) * std::max(view.height, 0);
  const auto bad = [&](const std::string& what) {
    return std::invalid_argument(std::string(who) + ": view " + std::to_string(vi) +
                                 (view.camera.name.empty() ? "" : " (" + view.camera.name + ")") +
                                 ": " + what);
  };
  if (view.width <= 0 || view.height <= 0)
    throw bad("size " + std::to_string(view.width) + "x" + std::to_string(view.height));
  // The mask term reads a 2 x 2 footprint of its distance planes.
  if (mask && (view.width < 2 || view.height < 2))
    throw bad("size " + std::to_string(view.width) + "x" + std::to_string(view.height) +
              ": the mask term needs at least 2x2 pixels");
  const auto plane = [&](const char* name, std::size_t got) {
    if (got != n)
      throw bad(std::string(name) + " has " + std::to_string(got) + " pixels, the view " +
                std::to_string(n));
  };
  if (orientation) {
    plane("weight", view.weight.size());
    plane("angle", view.angle.size());
  }
  if (mask) {
    plane("mask_distance", view.mask_distance.size());
    plane("silhouette_distance", view.silhouette_distance.size());
  }
  if (view.depth_step < 1 || view.depth_width < 0 || view.depth_height < 0 ||
      view.depth.size() != static_cast<std::size_t>(view.depth_width) * view.depth_height)
    throw bad("depth buffer of " + std::to_string(view.depth.size()) + " values for " +
              std::to_string(view.depth_width) + "x" + std::to_string(view.depth_height));
}

// The strands in Morton order of their roots (the first point of each): strands evaluated
// one after the other project near each other in every view and share its tables' cache lines.
// Non-finite roots sort as the box's corner.
std::vector<Eigen::Index> root_order(const Points& points, int L) {
  const Eigen::Index S = points.rows() / L;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (Eigen::Index s = 0; s < S; ++s) {
    const Eigen::Vector3d r = points.row(s * L).transpose();
    if (!r.allFinite()) continue;
    lo = lo.cwiseMin(r);
    hi = hi.cwiseMax(r);
  }
  std::vector<std::pair<std::uint32_t, Eigen::Index>> keyed(static_cast<std::size_t>(S));
  const auto spread = [](std::uint32_t x) {  // the 10 bits of x to every third bit
    x &= 0x3ff;
    x = (x | (x << 16)) & 0x030000ff;
    x = (x | (x << 8)) & 0x0300f00f;
    x = (x | (x << 4)) & 0x030c30c3;
    x = (x | (x << 2)) & 0x09249249;
    return x;
  };
  for (Eigen::Index s = 0; s < S; ++s) {
    std::uint32_t code = 0;
    for (int a = 0; a < 3; ++a) {
      const double extent = hi[a] - lo[a];
      const double t = extent > 0 ? (points(s * L, a) - lo[a]) / extent : 0.0;
      const double q = std::clamp(t == t ? t : 0.0, 0.0, 1.0) * 1023.0;
      code |= spread(static_cast<std::uint32_t>(q)) << a;
    }
    keyed[static_cast<std::size_t>(s)] = {code, s};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<Eigen::Index> order(keyed.size());
  for (std::size_t k = 0; k < keyed.size(); ++k) order[k] = keyed[k].second;
  return order;
}

ImageTermValues image_pass(const FitProblem& problem, const Points& points, int L,
                           double length_scale, const VisibilityOptions& visibility,
                           const ImageTermRequest& request, Points* gradient, ViewSubset subset,
                           const std::atomic<bool>* cancel, const char* who) {
  check_points(points, L, who);
  ImageTermValues out;
  const Eigen::Index S = points.rows() / L;
  const std::vector<int> views = view_list(problem, subset, who);
  if (S == 0 || views.empty() || (!request.orientation && !request.mask)) return out;
  const double norm_o =
      static_cast<double>(problem.views.size()) / views.size() / (static_cast<double>(S) * (L - 1));
  const double norm_m = 1.0 / (static_cast<double>(points.rows()) * views.size());

  // Views built by hand (not by build_fit_problem) get their index here.
  std::vector<FitViewIndex> built(views.size());
  ImageJob job;
  std::vector<ImageView>& iv = job.views;
  iv.resize(views.size());
  static const float no_depth = std::numeric_limits<float>::infinity();
  for (std::size_t k = 0; k < views.size(); ++k) {
    const FitView& view = problem.views[static_cast<std::size_t>(views[k])];
    check_view_planes(view, views[k], request.orientation, request.mask, who);
    const FitViewIndex* index = &view.index;
    if (!index->matches(view)) {
      built[k] = index_fit_view(view);
      index = &built[k];
    }
    ImageView& o = iv[k];
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) o.r[3 * a + b] = view.rotation(a, b);
      o.t[a] = view.translation[a];
    }
    o.fx = view.camera.fx;
    o.fy = view.camera.fy;
    o.cx = view.camera.cx;
    o.cy = view.camera.cy;
    o.width = view.width;
    o.height = view.height;
    o.tolerance = visibility.tolerance;
    const double k_mask = view.mask_depth / (view.camera.fx * length_scale);
    o.mask_k2 = k_mask * k_mask;
    o.mask_gradient = request.mask_scale * norm_m * 2 * o.mask_k2;
    o.orientation_gradient = request.orientation_scale * norm_o;
    o.tiles = index->tiles.data();
    o.tiles_x = index->tiles_x;
    o.mask_open_sums = index->mask_open_sums.data();
    o.weighted_sums = index->weighted_sums.data();
    o.silhouette_open_sums = index->silhouette_open_sums.data();
    o.block_max_depth = index->block_max_depth.data();
    o.blocks_x = index->blocks_x;
    o.samples = index->samples.data();
    o.mask_distance = view.mask_distance.data();
    o.silhouette_distance = view.silhouette_distance.data();
    o.depth = view.depth.empty() ? &no_depth : view.depth.data();
    o.depth_width = view.depth_width;
    o.depth_height = view.depth_height;
    o.inv_depth_step = 1.0 / view.depth_step;
  }

  std::vector<double> part_o(static_cast<std::size_t>(S), 0.0), part_m(part_o.size(), 0.0);
  std::atomic<bool> stopped{false};
  job.points = &points;
  job.L = L;
  job.orientation = request.orientation;
  job.mask = request.mask;
  job.gradient = gradient;
  job.part_o = part_o.data();
  job.part_m = part_m.data();
  job.cancel = cancel;
  job.stopped = &stopped;
  const RangeKernel kernel = range_kernel(request.simd);
  // Strands in blocks of neighbours, every view for a block before the next: the block's points
  // and gradient rows are read and written once. Every strand's sums and gradient rows belong to
  // one task and its views are added in order, so the result depends neither on the thread
  // count nor on the order.
  const std::vector<Eigen::Index> order = root_order(points, L);
  job.order = order.data();
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, S, kImageBlock),
                    [&](const auto& range) { kernel(job, range.begin(), range.end()); });
  if (request.orientation) out.orientation = norm_o * ordered_sum(part_o);
  if (request.mask) out.mask = norm_m * ordered_sum(part_m);
  return out;
}

}  // namespace

ImageTermValues image_terms(const FitProblem& problem, const Points& points, int L,
                            double length_scale, const VisibilityOptions& visibility,
                            const ImageTermRequest& request, Points* gradient, ViewSubset views,
                            const std::atomic<bool>* cancel) {
  return image_pass(problem, points, L, length_scale, visibility, request, gradient, views, cancel,
                    "image_terms");
}

double orientation_term(const FitProblem& problem, const Points& points, int L,
                        const VisibilityOptions& visibility, double scale, Points* gradient,
                        ViewSubset subset, const std::atomic<bool>* cancel) {
  ImageTermRequest request;
  request.mask = false;
  request.orientation_scale = scale;
  // The length scale only enters the mask term.
  return image_pass(problem, points, L, 1.0, visibility, request, gradient, subset, cancel,
                    "orientation_term")
      .orientation;
}

double mask_term(const FitProblem& problem, const Points& points, int L, double length_scale,
                 const VisibilityOptions& visibility, double scale, Points* gradient,
                 ViewSubset subset, const std::atomic<bool>* cancel) {
  ImageTermRequest request;
  request.orientation = false;
  request.mask_scale = scale;
  return image_pass(problem, points, L, length_scale, visibility, request, gradient, subset, cancel,
                    "mask_term")
      .mask;
}

namespace {

// The chamfer term's uniform grid over the points, with the points sorted by cell: cell c holds
// order[start[c] .. start[c + 1]), their coordinates in the same order in xyz, so that a query
// reads each cell's points from consecutive memory.
struct PointGrid {
  Eigen::RowVector3d lo;
  double cell = 0;
  Eigen::Vector3i n;
  const std::uint32_t* start = nullptr;
  const std::uint32_t* order = nullptr;
  const double* xyz = nullptr;

  int cell_of(double x, int a) const {
    return std::clamp(static_cast<int>(std::floor((x - lo[a]) / cell)), 0, n[a] - 1);
  }
};

// The points' box, min x y z, max x y z.
std::array<double, 6> point_box(const Points& points) {
  using Box = std::array<double, 6>;
  const double inf = std::numeric_limits<double>::infinity();
  return tbb::parallel_reduce(
      tbb::blocked_range<Eigen::Index>(0, points.rows(), 4096),
      Box{inf, inf, inf, -inf, -inf, -inf},
      [&](const auto& range, Box b) {
        for (Eigen::Index i = range.begin(); i != range.end(); ++i)
          for (int a = 0; a < 3; ++a) {
            b[a] = std::min(b[a], points(i, a));
            b[3 + a] = std::max(b[3 + a], points(i, a));
          }
        return b;
      },
      [](Box a, const Box& b) {
        for (int k = 0; k < 3; ++k)
          a[k] = std::min(a[k], b[k]), a[3 + k] = std::max(a[3 + k], b[3 + k]);
        return a;
      });
}

// The grid over the points: about eight points per cell of their box (more per occupied cell
// on hair-like sets), since finer cells cost more in visits than they save in distances; the
// points sorted into it by counting. Its buffers are kept between calls per calling thread
// (fresh buffers of this size cost a page fault per 4 KiB page every iteration of a fit), so the
// grid is valid until this thread's next call.
PointGrid sorted_point_grid(const Points& points, double reach) {
  const Eigen::Index P = points.rows();
  const std::array<double, 6> box = point_box(points);
  PointGrid g;
  g.lo = Eigen::RowVector3d(box[0], box[1], box[2]);
  const Eigen::RowVector3d hi(box[3], box[4], box[5]);
  const Eigen::RowVector3d extent = (hi - g.lo).cwiseMax(1e-9);
  const double volume = extent.prod();
  double cell = std::cbrt(volume / std::max<double>(1.0, P / 8.0));
  g.cell = std::max({cell, extent.maxCoeff() / 256.0, reach / 8, 1e-6});
  for (int a = 0; a < 3; ++a) g.n[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / g.cell)));
  const std::size_t cells = static_cast<std::size_t>(g.n.x()) * g.n.y() * g.n.z();
  // (Named through references: inside the parallel loops a thread_local name would be the
  // worker thread's own.)
  thread_local std::vector<std::uint32_t> kept_id, kept_start, kept_order;
  thread_local std::vector<double> kept_xyz;
  std::vector<std::uint32_t>&id = kept_id, &start = kept_start, &order = kept_order;
  std::vector<double>& xyz = kept_xyz;
  id.resize(static_cast<std::size_t>(P));
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, P, 4096), [&](const auto& range) {
    for (Eigen::Index i = range.begin(); i != range.end(); ++i) {
      const double* p = points.data() + 3 * i;
      id[i] = static_cast<std::uint32_t>(
          g.cell_of(p[0], 0) + g.n.x() * (g.cell_of(p[1], 1) + g.n.y() * g.cell_of(p[2], 2)));
    }
  });
  start.assign(cells + 1, 0);
  order.resize(static_cast<std::size_t>(P));
  for (Eigen::Index i = 0; i < P; ++i) ++start[id[i] + 1];
  for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
  xyz.resize(3 * static_cast<std::size_t>(P));
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (Eigen::Index i = 0; i < P; ++i) {
      const std::uint32_t e = fill[id[i]]++;
      order[e] = static_cast<std::uint32_t>(i);
      std::copy_n(points.data() + 3 * i, 3, xyz.data() + 3 * std::size_t(e));
    }
  }
  g.start = start.data();
  g.order = order.data();
  g.xyz = xyz.data();
  return g;
}

constexpr std::uint32_t kNoPoint = std::numeric_limits<std::uint32_t>::max();

// The point nearest to q within reach (the lowest index among equals), kNoPoint when none, and
// its squared distance (reach^2 when none): the grid's cells ring by ring around q's cell, until
// the next ring cannot hold anything nearer.
std::uint32_t nearest_point(const PointGrid& g, double qx, double qy, double qz, double reach,
                            double* dist2) {
  const Eigen::RowVector3d& lo = g.lo;
  const double cell = g.cell;
  const Eigen::Vector3i& n = g.n;
  const std::uint32_t* start = g.start;
  const int ci = g.cell_of(qx, 0), cj = g.cell_of(qy, 1), ck = g.cell_of(qz, 2);
  // The query's distance to the faces of its own cell: every cell of ring r + 1 is at least
  // r cells and this far away.
  double margin = std::numeric_limits<double>::infinity();
  {
    const double q[3] = {qx, qy, qz};
    const int c[3] = {ci, cj, ck};
    for (int a = 0; a < 3; ++a) {
      const double below = q[a] - (lo[a] + c[a] * cell), above = lo[a] + (c[a] + 1) * cell - q[a];
      margin = std::min({margin, std::max(below, 0.0), std::max(above, 0.0)});
    }
  }
  const double reach2 = reach * reach;
  double best = reach2;
  std::uint32_t best_i = kNoPoint;
  // Rings beyond reach + one cell cannot hold a point within reach.
  const int max_ring = std::min(n.maxCoeff(), static_cast<int>(std::ceil(reach / cell)) + 1);
  for (int r = 0; r <= max_ring; ++r) {
    for (int k = ck - r; k <= ck + r; ++k) {
      if (k < 0 || k >= n.z()) continue;
      for (int j = cj - r; j <= cj + r; ++j) {
        if (j < 0 || j >= n.y()) continue;
        const bool face = std::abs(k - ck) == r || std::abs(j - cj) == r;
        for (int i = ci - r; i <= ci + r; i += (face || r == 0) ? 1 : 2 * r) {
          if (i < 0 || i >= n.x()) continue;
          const std::size_t c = static_cast<std::size_t>(i) + n.x() * (j + n.y() * k);
          if (start[c] == start[c + 1]) continue;
          // A cell farther than the best so far cannot hold the nearest point (the margin
          // keeps ties with a lower index, whatever the rounding).
          const double bx = std::max({lo[0] + i * cell - qx, qx - lo[0] - (i + 1) * cell, 0.0});
          const double by = std::max({lo[1] + j * cell - qy, qy - lo[1] - (j + 1) * cell, 0.0});
          const double bz = std::max({lo[2] + k * cell - qz, qz - lo[2] - (k + 1) * cell, 0.0});
          if (bx * bx + by * by + bz * bz > best * (1 + 1e-9)) continue;
          const double* p = g.xyz + 3 * std::size_t(start[c]);
          for (std::uint32_t e = start[c]; e < start[c + 1]; ++e, p += 3) {
            const double dx = p[0] - qx, dy = p[1] - qy, dz = p[2] - qz;
            const double d = dx * dx + dy * dy + dz * dz;
            if (d < best || (d == best && best_i != kNoPoint && g.order[e] < best_i)) {
              best = d;
              best_i = g.order[e];
            }
          }
        }
      }
    }
    // Cells of the next ring lie at least r cells and the margin from the query.
    const double bound = r * cell + margin;
    if (best_i != kNoPoint && best <= bound * bound) break;
  }
  *dist2 = best;
  return best_i;
}

}  // namespace

double chamfer_term(const FitProblem& problem, const Points& points, int L, double length_scale,
                    double scale, Points* gradient, double reach) {
  check_points(points, L, "chamfer_term");
  const Eigen::Index M = problem.surface_samples.rows(), P = points.rows();
  if (M == 0 || P == 0) return 0.0;
  const PointGrid grid = sorted_point_grid(points, reach);
  std::vector<std::uint32_t> nearest(static_cast<std::size_t>(M));
  std::vector<double> dist2(static_cast<std::size_t>(M));
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, M, 64), [&](const auto& range) {
    for (Eigen::Index m = range.begin(); m != range.end(); ++m)
      nearest[m] = nearest_point(grid, problem.surface_samples(m, 0), problem.surface_samples(m, 1),
                                 problem.surface_samples(m, 2), reach, &dist2[m]);
  });
  const double inv = 1.0 / (length_scale * length_scale * M);
  if (gradient)
    for (Eigen::Index m = 0; m < M; ++m) {
      if (nearest[m] == kNoPoint || nearest[m] % L == 0) continue;  // nothing near, or a root
      gradient->row(nearest[m]) +=
          (scale * 2 * inv) * (points.row(nearest[m]) - problem.surface_samples.row(m));
    }
  return inv * ordered_sum(dist2);
}

double volume_term(const FitProblem& problem, const Points& points, int L, double length_scale,
                   double scale, Points* gradient) {
  check_points(points, L, "volume_term");
  const Eigen::Index S = points.rows() / L;
  if (S == 0 || problem.volume.empty()) return 0.0;
  const double norm = 1.0 / (static_cast<double>(S) * (L - 1) * length_scale * length_scale);
  const geom::ScalarGrid& grid = problem.volume;
  const Eigen::Vector3d box_lo = grid.origin.cast<double>();
  const Eigen::Vector3d box_hi = grid.box_max().cast<double>();
  std::vector<double> part(static_cast<std::size_t>(S), 0.0);
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, S, 16), [&](const auto& range) {
    for (Eigen::Index s = range.begin(); s != range.end(); ++s) {
      double sum = 0;
      for (int l = 1; l < L; ++l) {
        const Eigen::Index row = s * L + l;
        const double* q = points.data() + 3 * row;
        const Eigen::Vector3d p(q[0], q[1], q[2]);
        const Eigen::Vector3d pc = p.cwiseMax(box_lo).cwiseMin(box_hi);
        Eigen::Vector3d grad;
        double phi = sample_grid(grid, pc, &grad);
        // Beyond the grid the distance keeps growing with the distance to the box.
        const Eigen::Vector3d out = p - pc;
        if (out.x() != 0 || out.y() != 0 || out.z() != 0) {
          const double o = out.norm();
          if (o > 0) {
            phi += o;
            grad += out / o;
          }
        }
        if (!(phi > 0)) continue;
        sum += phi * phi;
        if (gradient) {
          const double g = scale * norm * 2 * phi;
          double* d = gradient->data() + 3 * row;
          d[0] += g * grad.x();
          d[1] += g * grad.y();
          d[2] += g * grad.z();
        }
      }
      part[static_cast<std::size_t>(s)] = sum;
    }
  });
  return norm * ordered_sum(part);
}

double length_term(const StrandParam& param, const std::vector<double>& rest_length, double scale,
                   Points* offset_gradient) {
  const std::size_t S = param.strand_count();
  const int G = param.segments();
  if (rest_length.size() != S)
    throw std::invalid_argument("length_term: one rest length per strand needed");
  if (S == 0 || G < 1) return 0.0;
  const double norm = 1.0 / (static_cast<double>(S) * G);
  std::vector<double> part(S, 0.0);
  tbb::parallel_for(std::size_t(0), S, [&](std::size_t s) {
    const double l = rest_length[s];
    double sum = 0;
    for (int j = 0; j < G; ++j) {
      const Eigen::Index row = static_cast<Eigen::Index>(s) * G + j;
      const Eigen::RowVector3d d = param.offsets.row(row);
      const double len = d.norm();
      const double e = (len - l) / l;
      sum += e * e;
      if (offset_gradient && len > 0)
        offset_gradient->row(row) += (scale * norm * 2 * e / (l * len)) * d;
    }
    part[s] = sum;
  });
  return norm * ordered_sum(part);
}

double curvature_term(const StrandParam& param, const std::vector<double>& rest_length,
                      double scale, Points* offset_gradient) {
  const std::size_t S = param.strand_count();
  const int G = param.segments();
  if (rest_length.size() != S)
    throw std::invalid_argument("curvature_term: one rest length per strand needed");
  if (S == 0 || G < 2) return 0.0;
  const double norm = 1.0 / (static_cast<double>(S) * (G - 1));
  std::vector<double> part(S, 0.0);
  tbb::parallel_for(std::size_t(0), S, [&](std::size_t s) {
    const double il2 = 1.0 / (rest_length[s] * rest_length[s]);
    double sum = 0;
    for (int j = 0; j + 1 < G; ++j) {
      const Eigen::Index row = static_cast<Eigen::Index>(s) * G + j;
      const Eigen::RowVector3d dd = param.offsets.row(row + 1) - param.offsets.row(row);
      sum += dd.squaredNorm() * il2;
      if (offset_gradient) {
        const Eigen::RowVector3d g = (scale * norm * 2 * il2) * dd;
        offset_gradient->row(row + 1) += g;
        offset_gradient->row(row) -= g;
      }
    }
    part[s] = sum;
  });
  return norm * ordered_sum(part);
}

}  // namespace ss::fit
