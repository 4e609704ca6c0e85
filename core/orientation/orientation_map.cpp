#include "core/orientation/orientation_map.hpp"

#include "core/memory/huge_pages.hpp"
#include "core/orientation/band_pass.hpp"

#include <immintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>
#include <thread>

namespace ss {

namespace {

constexpr int kHalo = kGaborMaxHalfSize;  // 8: every kernel fits in 17x17
constexpr int kBlock = 64;                // pixels of a tile row handled together
constexpr int kBlockRows = 6;             // matrix rows per register block; 180 = 30 x 6

// The bank's symmetries. Every kernel is point-symmetric, and the lattice maps M: (x, y) ->
// (-x, y) and T: (x, y) -> (y, x) permute the bank: g_b o M = g_{180-b}, g_b o T = g_{90-b},
// g_b o MT = g_{90+b}. For a character chi = (chi(M), chi(T)) of the group {1, M, T, MT} let
// g_b^chi = 1/4 sum_h chi(h) g_b o h; then g_{h.b} = sum_chi chi(h) g_b^chi, so the four bins
// b, 180-b, 90-b, 90+b follow from four correlations with the g_b^chi (b = 0..45). Each g_b^chi
// transforms like chi, so its correlation only needs, per orbit of offsets under the group and
// point reflection, the chi-signed sum of the samples of the orbit: one coefficient per orbit.
// Characters are numbered 0 (+,+), 1 (+,-), 2 (-,+), 3 (-,-) as (chi(M), chi(T)).
constexpr int kCharacters = 4;
constexpr int kRepBins = 46;  // b = 0..45

// One orbit of offsets, represented by (x, y) with 0 <= x <= y: type 0 is the origin, 1 an axis
// point (x = 0: (0, ±y), (±y, 0)), 2 a diagonal point (x = y: (±x, ±x)), 3 a generic one (eight
// points). row[k] is the sum row of character k, -1 where the character vanishes on the orbit.
struct Orbit {
  int x = 0, y = 0, type = 0;
  int row[kCharacters] = {-1, -1, -1, -1};
};

// Six consecutive matrix rows and the sum rows their kernels touch.
struct RowBlock {
  int first_row = 0;
  std::vector<int> col_offsets;  // sum row * kBlock, for every sum any of the six rows uses
  std::vector<float> coef;       // col_offsets.size() x kBlockRows
};

// Matrix row q_row[k][b] (-1 if absent) holds g_b^chi_k over the sums. Absent: characters with
// chi(M) = -1 for b = 0 (g_0 o M = g_0) and with chi(T) = -1 for b = 45 (g_45 o T = g_45), which
// leaves exactly 180 rows.
struct Plan {
  std::vector<Orbit> orbits;
  int sum_rows = 0;
  int q_row[kCharacters][kRepBins];
  std::vector<RowBlock> blocks;
  double max_kernel_norm = 0.0;  // max_b ||g_b||_2
};

constexpr bool character_present(int k, int b) {
  const bool flips_m = k >= 2, flips_t = k % 2 == 1;
  return !(b == 0 && flips_m) && !(b == 45 && flips_t);
}

const Plan& plan() {
  static const Plan p = [] {
    Plan plan;
    const auto& bank = gabor_bank();
    auto covered = [&](int x, int y) {
      for (const GaborKernel& k : bank)
        if (k.at(x, y) != 0.0 || k.at(y, x) != 0.0) return true;
      return false;
    };
    for (int y = 0; y <= kHalo; ++y)
      for (int x = 0; x <= y; ++x) {
        if (!covered(x, y)) continue;
        Orbit o;
        o.x = x;
        o.y = y;
        o.type = x == 0 && y == 0 ? 0 : x == 0 ? 1 : x == y ? 2 : 3;
        for (int k = 0; k < kCharacters; ++k) {
          const bool flips_m = k >= 2, flips_t = k % 2 == 1;
          // A character that is -1 on an element fixing the orbit's points has no sum.
          const bool vanishes =
              (o.type == 0 && k != 0) || (o.type == 1 && flips_m) || (o.type == 2 && flips_t);
          if (!vanishes) o.row[k] = plan.sum_rows++;
        }
        plan.orbits.push_back(o);
      }

    // Coefficients g_b^chi at each orbit's representative, in double first.
    int rows = 0;
    std::vector<std::vector<double>> a;
    for (int k = 0; k < kCharacters; ++k)
      for (int b = 0; b < kRepBins; ++b) {
        plan.q_row[k][b] = -1;
        if (!character_present(k, b)) continue;
        plan.q_row[k][b] = rows++;
        const double sm = k >= 2 ? -1.0 : 1.0, st = k % 2 == 1 ? -1.0 : 1.0;
        const GaborKernel& g = bank[b];
        std::vector<double> row(plan.sum_rows, 0.0);
        for (const Orbit& o : plan.orbits)
          if (o.row[k] >= 0)
            row[o.row[k]] = 0.25 * (g.at(o.x, o.y) + sm * g.at(-o.x, o.y) + st * g.at(o.y, o.x) +
                                    sm * st * g.at(-o.y, o.x));
        a.push_back(std::move(row));
      }
    for (int first = 0; first < rows; first += kBlockRows) {
      RowBlock rb;
      rb.first_row = first;
      for (int c = 0; c < plan.sum_rows; ++c) {
        bool used = false;
        for (int r = 0; r < kBlockRows; ++r) used = used || a[first + r][c] != 0.0;
        if (!used) continue;
        rb.col_offsets.push_back(c * kBlock);
        for (int r = 0; r < kBlockRows; ++r) rb.coef.push_back(static_cast<float>(a[first + r][c]));
      }
      plan.blocks.push_back(std::move(rb));
    }
    for (const GaborKernel& k : bank) {
      double n2 = 0.0;
      for (double v : k.values) n2 += v * v;
      plan.max_kernel_norm = std::max(plan.max_kernel_norm, std::sqrt(n2));
    }
    return plan;
  }();
  return p;
}

// Per pixel of a block, as floats so the vector code stores them directly.
struct BlockResult {
  alignas(64) float bin[kBlock];
  alignas(64) float peak[kBlock];
  alignas(64) float sum[kBlock];
  alignas(64) float weighted[kBlock];  // sum_b F_b d^2, d in bins (degrees)
  alignas(64) float close[kBlock];
};

}  // namespace

// ---- the vector kernels, once per instruction set ----

// The AVX-512 and AVX2 kernels fuse the multiply-adds of the matrix product and of the energies
// (SS_SIMD_FMA 1); SSE2 has no fused form and rounds them twice.
#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq,avx512vl,avx512bw,avx2,fma")
namespace simd_avx512 {
namespace {
#define SS_SIMD_BYTES 64
#define SS_SIMD_FMA 1
#include "core/simd/lanes.inl"
#undef SS_SIMD_FMA
#undef SS_SIMD_BYTES
using V = VF;
constexpr int kLanes = kFloatLanes;
constexpr int kRegisterBlock = 4;  // 6 x 4 accumulators of 32 registers
#include "core/orientation/orientation_kernels.inl"
}  // namespace
}  // namespace simd_avx512
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx2,fma")
namespace simd_avx2 {
namespace {
#define SS_SIMD_BYTES 32
#define SS_SIMD_FMA 1
#include "core/simd/lanes.inl"
#undef SS_SIMD_FMA
#undef SS_SIMD_BYTES
using V = VF;
constexpr int kLanes = kFloatLanes;
constexpr int kRegisterBlock = 2;  // 6 x 2 accumulators of 16 registers
#include "core/orientation/orientation_kernels.inl"
}  // namespace
}  // namespace simd_avx2
#pragma GCC pop_options

namespace simd_sse2 {
namespace {
#define SS_SIMD_BYTES 16
#define SS_SIMD_FMA 0
#include "core/simd/lanes.inl"
#undef SS_SIMD_FMA
#undef SS_SIMD_BYTES
using V = VF;
constexpr int kLanes = kFloatLanes;
constexpr int kRegisterBlock = 2;
#include "core/orientation/orientation_kernels.inl"
}  // namespace
}  // namespace simd_sse2

namespace {

struct Kernels {
  void (*build_sums)(const Plan&, const float*, int, int, int, float*);
  void (*multiply)(const Plan&, const float*, float*);
  void (*reduce)(const Plan&, const float*, const float*, float*, BlockResult&);
  void (*column_energy)(const float*, int, int, float*);
  void (*block_margin)(const float*, int, float, float*);
};

Kernels kernels_for(SimdLevel level) {
  switch (effective_simd_level(level)) {
    case SimdLevel::Avx512:
      return {simd_avx512::build_sums, simd_avx512::multiply, simd_avx512::reduce,
              simd_avx512::column_energy, simd_avx512::block_margin};
    case SimdLevel::Avx2:
      return {simd_avx2::build_sums, simd_avx2::multiply, simd_avx2::reduce,
              simd_avx2::column_energy, simd_avx2::block_margin};
    default:
      return {simd_sse2::build_sums, simd_sse2::multiply, simd_sse2::reduce,
              simd_sse2::column_energy, simd_sse2::block_margin};
  }
}

// Rounding of the float path, relative to max_b ||g_b|| * ||patch||_2 (u = 2^-24). The worst case
// of the analysis (signed sums of up to eight samples, rows of up to 63 products, two levels of
// sums and differences between the characters, Cauchy-Schwarz on the rest) is about 150 u, but
// rounding errors do not all align: measured over noise, line and aliased test images with all
// three instruction sets the largest error is 2.2 u and the mean 0.2 u. 16 u keeps a factor of
// seven over the measurement; test_orientation_map checks the measured error stays below half.
constexpr double kFloatErrorBound = 16.0 * std::numeric_limits<float>::epsilon() / 2.0;

// n copies of value, the pages advised to be huge before they are first touched (see
// band_pass.cpp).
template <class T>
void fresh(std::vector<T>& v, std::size_t n, T value) {
  v.clear();
  v.reserve(n);
  advise_huge_pages(v.data(), n * sizeof(T));
  v.assign(n, value);
}

int wrap(int i, int n) {
  const int m = i % n;
  return m < 0 ? m + n : m;
}

// Exact response of bin b at tile pixel (x, y), in double, from the haloed tile.
double exact_response(const float* T, int ts, int x, int y, int b) {
  const GaborKernel& k = gabor_bank()[b];
  double sum = 0.0;
  std::size_t i = 0;
  for (int dy = -k.half_height; dy <= k.half_height; ++dy) {
    const float* row = T + static_cast<std::ptrdiff_t>(y + kHalo + dy) * ts + x + kHalo;
    for (int dx = -k.half_width; dx <= k.half_width; ++dx) sum += k.values[i++] * row[dx];
  }
  return sum;
}

struct TileScratch {
  std::vector<float> tile, energy, sums, q, f;
  std::vector<int> columns;
  alignas(64) float margin[kBlock];
  BlockResult result;
};

// orientation_map_from_band's input checks: size, samples, mask and tile size.
void check_band_input(const FloatImage& band, const OrientationOptions& options) {
  if (band.width <= 0 || band.height <= 0)
    throw std::invalid_argument("orientation map: empty image");
  if (band.pixels.size() != band.pixel_count())
    throw std::invalid_argument("orientation map: " + std::to_string(band.pixels.size()) +
                                " samples for a " + std::to_string(band.width) + "x" +
                                std::to_string(band.height) + " image");
  const MaskImage* mask = options.mask;
  if (mask && (mask->width != band.width || mask->height != band.height ||
               mask->pixels.size() != mask->pixel_count()))
    throw std::invalid_argument("orientation map: the mask is " + std::to_string(mask->width) +
                                "x" + std::to_string(mask->height) + ", the image " +
                                std::to_string(band.width) + "x" + std::to_string(band.height));
  if (options.tile_size < 16 || options.tile_size > 4096)
    throw std::invalid_argument("orientation map: tile size " + std::to_string(options.tile_size) +
                                " is not in 16..4096");
  for (float v : band.pixels)
    if (!std::isfinite(v)) throw std::invalid_argument("orientation map: non-finite sample");
}

// What every tile of one map shares.
struct MapJob {
  const FloatImage& band;
  const OrientationOptions& options;
  const Plan& plan;
  Kernels kernels;
  int tile, tiles_x;
  float margin_scale;
  OrientationMap& map;
};

// One tile's place in the image: its first pixel, size, blocks and the haloed buffer's shape.
struct TileShape {
  int tx0, ty0, tw, th, blocks, ts, rows;
};

TileShape tile_shape(const MapJob& job, std::size_t index) {
  TileShape t;
  t.tx0 = static_cast<int>(index % job.tiles_x) * job.tile;
  t.ty0 = static_cast<int>(index / job.tiles_x) * job.tile;
  t.tw = std::min(job.tile, job.band.width - t.tx0);
  t.th = std::min(job.tile, job.band.height - t.ty0);
  t.blocks = (t.tw + kBlock - 1) / kBlock;
  t.ts = t.blocks * kBlock + 2 * kHalo;
  t.rows = t.th + 2 * kHalo;
  return t;
}

// Whether the tile has no pixel inside the mask (then it is skipped).
bool tile_outside_mask(const MaskImage& mask, const TileShape& t) {
  bool any = false;
  for (int y = t.ty0; y < t.ty0 + t.th && !any; ++y)
    for (int x = t.tx0; x < t.tx0 + t.tw && !any; ++x) any = mask.inside(x, y);
  return !any;
}

// The tile with its halo into s.tile, read periodically over the whole image (the reference's
// border), and its column energies into s.energy; the other buffers sized.
void load_haloed_tile(const MapJob& job, const TileShape& t, TileScratch& s) {
  const int W = job.band.width, H = job.band.height;
  s.tile.resize(static_cast<std::size_t>(t.rows) * t.ts);
  s.columns.resize(t.ts);
  for (int c = 0; c < t.ts; ++c) s.columns[c] = wrap(t.tx0 - kHalo + c, W);
  for (int r = 0; r < t.rows; ++r) {
    const float* src =
        job.band.pixels.data() + static_cast<std::size_t>(wrap(t.ty0 - kHalo + r, H)) * W;
    float* dst = s.tile.data() + static_cast<std::size_t>(r) * t.ts;
    for (int c = 0; c < t.ts; ++c) dst[c] = src[s.columns[c]];
  }
  s.energy.resize(static_cast<std::size_t>(t.th) * t.ts);
  job.kernels.column_energy(s.tile.data(), t.ts, t.th, s.energy.data());
  s.sums.resize(static_cast<std::size_t>(job.plan.sum_rows) * kBlock);
  s.q.resize(static_cast<std::size_t>(kOrientationBins) * kBlock);
  s.f.resize(static_cast<std::size_t>(kOrientationBins) * kBlock);
}

// One pixel's bin, peak and eq. 1 sums, for pixel i of the block at tile column xb, row y.
struct PixelResult {
  int bin;
  float peak;
  double weighted, sum;
};

// The candidates within the rounding margin of the float maximum evaluated exactly, the lowest
// bin winning a tie like the direct method's first-maximum rule; the sums redone with them.
PixelResult settle_tie(const TileScratch& s, int ts, int xb, int y, int i) {
  const BlockResult& r = s.result;
  PixelResult out{static_cast<int>(r.bin[i]), r.peak[i], r.weighted[i], r.sum[i]};
  const float threshold = r.peak[i] - s.margin[i];
  double best = -1.0;
  std::vector<std::pair<int, double>> exact;
  for (int b = 0; b < kOrientationBins; ++b)
    if (s.f[b * kBlock + i] >= threshold) {
      const double v = std::abs(exact_response(s.tile.data(), ts, xb + i, y, b));
      exact.emplace_back(b, v);
      if (v > best) best = v, out.bin = b;
    }
  out.peak = static_cast<float>(best);
  out.sum = 0.0;
  out.weighted = 0.0;
  std::size_t e = 0;
  for (int b = 0; b < kOrientationBins; ++b) {
    double f = s.f[b * kBlock + i];
    if (e < exact.size() && exact[e].first == b) f = exact[e++].second;
    int d = std::abs(out.bin - b);
    d = std::min(d, kOrientationBins - d);
    out.sum += f;
    out.weighted += f * d * d;
  }
  return out;
}

// The block's first n pixels (from image index row0) into the map, from the kernels' result:
// masked pixels are left as they are, near-ties settled when asked.
void write_block(const MapJob& job, const TileScratch& s, int ts, int xb, int y, int n,
                 std::size_t row0) {
  constexpr double kDegToRad2 = (std::numbers::pi / 180.0) * (std::numbers::pi / 180.0);
  const OrientationOptions& options = job.options;
  const MaskImage* mask = options.mask;
  OrientationMap& map = job.map;
  const BlockResult& r = s.result;
  for (int i = 0; i < n; ++i) {
    const std::size_t o = row0 + i;
    if (mask && mask->pixels[o] <= 127) continue;
    PixelResult px{static_cast<int>(r.bin[i]), r.peak[i], r.weighted[i], r.sum[i]};
    // Another bin within twice the rounding bound of the maximum may be the true maximum.
    // When twice the bound is below tie_tolerance times the (lower bound of the) true
    // maximum, any such bin is a near-tie the float path may resolve either way; otherwise
    // the candidates are evaluated exactly.
    const double margin = s.margin[i];
    if (options.settle_ties && r.close[i] > 1.5f &&
        margin > options.tie_tolerance * (r.peak[i] - 0.5 * margin))
      px = settle_tie(s, ts, xb, y, i);
    map.bins[o] = static_cast<std::uint8_t>(px.bin);
    map.variance[o] =
        px.sum > 0.0 ? static_cast<float>(px.weighted / px.sum * kDegToRad2) : kMaskedVariance;
    if (options.keep_peak) map.peak[o] = px.peak;
  }
}

// Every block of kBlock pixels of tile `index` with a pixel inside the mask: the orbit sums,
// the matrix product, the rounding margins and the reduction, written to the map.
void process_tile(const MapJob& job, std::size_t index, TileScratch& s) {
  const TileShape t = tile_shape(job, index);
  const MaskImage* mask = job.options.mask;
  if (mask && tile_outside_mask(*mask, t)) return;
  load_haloed_tile(job, t, s);
  const Plan& p = job.plan;
  const Kernels& kern = job.kernels;
  const int W = job.band.width;
  for (int y = 0; y < t.th; ++y) {
    for (int bx = 0; bx < t.blocks; ++bx) {
      const int xb = bx * kBlock;
      const int n = std::min(kBlock, t.tw - xb);
      const std::size_t row0 = static_cast<std::size_t>(t.ty0 + y) * W + t.tx0 + xb;
      if (mask) {
        bool any = false;
        for (int i = 0; i < n && !any; ++i) any = mask->pixels[row0 + i] > 127;
        if (!any) continue;
      }
      kern.build_sums(p, s.tile.data(), t.ts, y, xb, s.sums.data());
      kern.multiply(p, s.sums.data(), s.q.data());
      kern.block_margin(s.energy.data() + static_cast<std::size_t>(y) * t.ts, xb, job.margin_scale,
                        s.margin);
      kern.reduce(p, s.q.data(), s.margin, s.f.data(), s.result);
      write_block(job, s, t.ts, xb, y, n, row0);
    }
  }
}

}  // namespace

double orientation_float_error_bound() {
  return kFloatErrorBound;
}

OrientationMap orientation_map_from_band(const FloatImage& band,
                                         const OrientationOptions& options) {
  check_band_input(band, options);
  const Plan& p = plan();
  const int W = band.width, H = band.height, tile = options.tile_size;
  const int tiles_x = (W + tile - 1) / tile, tiles_y = (H + tile - 1) / tile;
  const std::size_t tile_count = static_cast<std::size_t>(tiles_x) * tiles_y;

  OrientationMap map;
  map.width = W;
  map.height = H;
  fresh(map.bins, map.pixel_count(), std::uint8_t{0});
  fresh(map.variance, map.pixel_count(), kMaskedVariance);
  if (options.keep_peak) fresh(map.peak, map.pixel_count(), 0.0f);
  const MapJob job{band,
                   options,
                   p,
                   kernels_for(options.simd),
                   tile,
                   tiles_x,
                   static_cast<float>(2.0 * kFloatErrorBound * p.max_kernel_norm),
                   map};

  std::atomic<std::size_t> done{0};
  std::atomic<bool> cancelled{false};
  std::mutex progress_mutex;
  const std::thread::id caller = std::this_thread::get_id();
  // Buffers are reused by every tile a thread processes: fresh ones per tile would cost page
  // faults and zero-filling comparable to a tenth of the work.
  tbb::enumerable_thread_specific<TileScratch> scratches;
  auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tile_count, 1),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        TileScratch& scratch = scratches.local();
                        for (std::size_t t = range.begin(); t < range.end(); ++t) {
                          if (cancelled.load(std::memory_order_relaxed)) return;
                          process_tile(job, t, scratch);
                          const std::size_t n = done.fetch_add(1) + 1;
                          if (options.progress && std::this_thread::get_id() == caller) {
                            std::lock_guard<std::mutex> lock(progress_mutex);
                            if (!options.progress(static_cast<double>(n) / tile_count))
                              cancelled.store(true);
                          }
                        }
                      });
  };
  if (options.threads > 0) {
    tbb::task_arena arena(options.threads);
    arena.execute(run);
  } else {
    run();
  }
  if (cancelled.load()) throw OrientationCancelled();
  if (options.progress) options.progress(1.0);
  return map;
}

OrientationMap compute_orientation_map(const RgbImage& image, const OrientationOptions& options) {
  const FloatImage band = band_pass(grey_image(image), options.threads);
  return orientation_map_from_band(band, options);
}

}  // namespace ss
