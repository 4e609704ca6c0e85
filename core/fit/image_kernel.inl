// The image terms' inner loops, included by fit_terms.cpp once per instruction set inside its
// own namespace after core/simd/lanes.inl: 2 doubles per vector (SSE2, the x86-64 baseline), 4
// (AVX2 + FMA) or 8 (AVX-512). No include guard: it is meant to be included more than once.
// Expects ImageView, ImageJob, ImageScratch, the FitViewIndex types, <immintrin.h> and <cstring>
// to be available. Lanes that fail a test are carried as zeros; a group of lanes that all fail
// skips the rest of its work.

inline constexpr int N = kDoubleLanes;

// atan(s / c) in [-pi/2, pi/2] per lane, as periodic_atan.
inline VD periodic_atan(VD s, VD c) {
  constexpr double P0 = -8.750608600031904122785e-1, P1 = -1.615753718733365076637e1,
                   P2 = -7.500855792314704667340e1, P3 = -1.228866684490136173410e2,
                   P4 = -6.485021904942025371773e1;
  constexpr double Q0 = 2.485846490142306297962e1, Q1 = 1.650270098316988542046e2,
                   Q2 = 4.328810604912902668951e2, Q3 = 4.853903996359136964868e2,
                   Q4 = 1.945506571482613964425e2;
  const VD as = vabs(s), ac = vabs(c);
  const ML steep = as > ac;
  const VD num = steep ? ac : as, den = steep ? as : ac;
  // t = num / den in [0, 1]; above 0.66, x = (t - 1) / (t + 1) = (num - den) / (num + den):
  // one division either way.
  const ML big = num > 0.66 * den;
  const ML ok = den > 0;
  const VD x =
      zero_unless(ok, (big ? num - den : num) / (ok ? (big ? num + den : den) : splat(1.0)));
  const VD y = zero_unless(big, splat(std::numbers::pi / 4));
  const VD more = zero_unless(big, splat(0.5 * 6.123233995736765886130e-17));
  const VD z = x * x;
  const VD p = (((P0 * z + P1) * z + P2) * z + P3) * z + P4;
  const VD q = ((((z + Q0) * z + Q1) * z + Q2) * z + Q3) * z + Q4;
  VD a = y + ((x * (z * p / q) + x) + more);
  a = steep ? std::numbers::pi / 2 - a : a;
  return ((s < 0) ^ (c < 0)) ? -a : a;
}

// FitView::depth_at at the pixels (xi, yi) of the image, +inf outside the buffer.
inline VD depth_at(const ImageView& view, VI xi, VI yi) {
  // floor(x / step) for integer x: (x + 0.5) / step is at least 0.5 / step from an integer.
  const VI i = to_int((to_double(xi) + 0.5) * view.inv_depth_step);
  const VI j = to_int((to_double(yi) + 0.5) * view.inv_depth_step);
  const VI in = (i < view.depth_width) & (j < view.depth_height);
  const VD d = gather_as_double(view.depth, in & (j * view.depth_width + i));
  return widen(in) ? d : std::numeric_limits<double>::infinity();
}

// strand_in_view's phases, each force-inlined into it: they are split for reading, and the
// kernel's speed depends on the whole strand staying one function (its arrays in registers and
// L1, no calls per strand and view).

// Points per chunk: a chunk with nothing to read under it skips a term's per-point work.
constexpr int kChunk = 32;
static_assert(kChunk % N == 0, "groups of lanes never straddle chunks");

// The strand's points in the view: pixel coordinates (u, v), camera depth z and its inverse,
// then padding points behind the camera, so that they never count.
[[gnu::always_inline]] inline void project_points(const ImageView& view, int L, const double* px,
                                                  const double* py, const double* pz,
                                                  ImageScratch& sc) {
  double* u = sc.u.data();
  double* v = sc.v.data();
  double* z = sc.z.data();
  double* iz = sc.iz.data();
  const double* r = view.r;
  for (int l = 0; l < L; l += N) {
    const VD x = load(px + l), y = load(py + l), w = load(pz + l);
    const VD cx = r[0] * x + r[1] * y + r[2] * w + view.t[0];
    const VD cy = r[3] * x + r[4] * y + r[5] * w + view.t[1];
    const VD cz = r[6] * x + r[7] * y + r[8] * w + view.t[2];
    const VD inv = 1.0 / cz;
    store(u + l, view.fx * cx * inv + view.cx);
    store(v + l, view.fy * cy * inv + view.cy);
    store(z + l, cz);
    store(iz + l, inv);
  }
  for (int l = L; l < L + 2 * N + 1; ++l) u[l] = v[l] = 0, z[l] = -1;
}

// The box's pixels clamped to the image (x0, y0, x1, y1); false when it misses the image.
[[gnu::always_inline]] inline bool box_pixels(const ImageView& view, const double* b, int* p) {
  if (!(b[2] >= 0 && b[3] >= 0 && b[0] < view.width && b[1] < view.height)) return false;
  p[0] = static_cast<int>(std::max(b[0], 0.0));
  p[1] = static_cast<int>(std::max(b[1], 0.0));
  p[2] = static_cast<int>(std::min(b[2], view.width - 1.0));
  p[3] = static_cast<int>(std::min(b[3], view.height - 1.0));
  return true;
}

// Tiles under the pixels p counted in one of the view's summed-area tables.
[[gnu::always_inline]] inline std::uint32_t tiles_counted(const ImageView& view, const int* p,
                                                          const std::uint32_t* sums) {
  return FitViewIndex::count(sums, view.tiles_x, p[0] >> 3, p[1] >> 3, p[2] >> 3, p[3] >> 3);
}

// Whether a term whose open tiles `sums` counts has anything to read under the box b.
[[gnu::always_inline]] inline bool box_open(const ImageView& view, const double* b,
                                            const std::uint32_t* sums) {
  // NaN bounds (coordinates overflowing) leave the term on.
  if (!(b[0] == b[0] && b[1] == b[1] && b[2] == b[2] && b[3] == b[3])) return true;
  int p[4];
  return box_pixels(view, b, p) && tiles_counted(view, p, sums) > 0;
}

// Whether the nearest point of a chunk lies behind the surfaces everywhere under its pixels p:
// the depth blocks' maxima are read until one is deep enough to show it.
[[gnu::always_inline]] inline bool chunk_hidden(const ImageView& view, const int* p,
                                                double nearest) {
  constexpr int B = FitViewIndex::kDepthBlock;
  double deepest = -std::numeric_limits<double>::infinity();
  for (int by = p[1] / B; by <= p[3] / B && nearest > deepest + view.tolerance; ++by)
    for (int bx = p[0] / B; bx <= p[2] / B; ++bx)
      deepest =
          std::max(deepest, static_cast<double>(view.block_max_depth[by * view.blocks_x + bx]));
  return nearest > deepest + view.tolerance;
}

// Which terms have anything to read in the view.
struct OpenTerms {
  bool mask = false, orientation = false;
};

// Per chunk of kChunk points, the tiles under it (sc.mask_chunk, sc.weighted_chunk): its points
// in front of the camera clamped to the image, and for its segments also the next chunk's first
// point (a midpoint lies between its ends).
[[gnu::always_inline]] inline OpenTerms mark_open_chunks(const ImageJob& job, const ImageView& view,
                                                         int L, ImageScratch& sc) {
  const double* u = sc.u.data();
  const double* v = sc.v.data();
  const double* z = sc.z.data();
  const int chunks = (L + kChunk - 1) / kChunk;
  std::uint8_t* mask_chunk = sc.mask_chunk.data();
  std::uint8_t* weighted_chunk = sc.weighted_chunk.data();
  OpenTerms open;
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (int c = 0; c < chunks; ++c) {
    VD u_lo = splat(inf), v_lo = splat(inf), u_hi = splat(-inf), v_hi = splat(-inf);
    VD z_lo = splat(inf);
    for (int l = c * kChunk; l < std::min((c + 1) * kChunk, L); l += N) {
      const VD zl = load(z + l);
      const ML front = zl > 1e-6;
      z_lo = vmin(z_lo, front ? zl : inf);
      const VD ul = load(u + l), vl = load(v + l);
      u_lo = vmin(u_lo, front ? ul : inf);
      v_lo = vmin(v_lo, front ? vl : inf);
      u_hi = vmax(u_hi, front ? ul : -inf);
      v_hi = vmax(v_hi, front ? vl : -inf);
    }
    double box[4] = {hmin(u_lo), hmin(v_lo), hmax(u_hi), hmax(v_hi)};  // low u, v; high u, v
    mask_chunk[c] = job.mask && box_open(view, box, view.mask_open_sums);
    double nearest = hmin(z_lo);
    const int next = (c + 1) * kChunk;
    if (next < L && z[next] > 1e-6) {
      box[0] = std::min(box[0], u[next]), box[1] = std::min(box[1], v[next]);
      box[2] = std::max(box[2], u[next]), box[3] = std::max(box[3], v[next]);
      nearest = std::min(nearest, z[next]);
    }
    weighted_chunk[c] = job.orientation && box_open(view, box, view.weighted_sums);
    // A chunk behind the surfaces everywhere under it is hidden: no orientation, and its mask
    // reads are of the silhouette's distance.
    int p[4];
    if ((mask_chunk[c] || weighted_chunk[c]) && box_pixels(view, box, p) &&
        chunk_hidden(view, p, nearest)) {
      weighted_chunk[c] = 0;
      mask_chunk[c] = mask_chunk[c] && tiles_counted(view, p, view.silhouette_open_sums) > 0;
    }
    open.mask |= mask_chunk[c] != 0;
    open.orientation |= weighted_chunk[c] != 0;
  }
  return open;
}

// Adds the mask term's sum over the open chunks to *mask_sum and, with a gradient, its dE/du
// and dE/dv to sc.gu, sc.gv; true when it added any.
[[gnu::always_inline]] inline bool add_mask_term(const ImageJob& job, const ImageView& view, int L,
                                                 ImageScratch& sc, double* mask_sum) {
  const double* u = sc.u.data();
  const double* v = sc.v.data();
  const double* z = sc.z.data();
  double* gu = sc.gu.data();
  double* gv = sc.gv.data();
  const std::uint8_t* mask_chunk = sc.mask_chunk.data();
  const std::uint64_t* tile_bits = reinterpret_cast<const std::uint64_t*>(view.tiles);
  const int tx = view.tiles_x;
  const bool grad = job.gradient != nullptr;
  const VD W = splat(static_cast<double>(view.width)), H = splat(static_cast<double>(view.height));
  bool touched = false;
  VD sum = splat(0.0);
  const int width = view.width, height = view.height;
  const VI wm2 = VI{} + std::max(width - 2, 0), hm2 = VI{} + std::max(height - 2, 0);
  for (int l = 0; l < L; l += N) {
    if (!mask_chunk[l / kChunk]) continue;
    const VD zl = load(z + l), ul = load(u + l), vl = load(v + l);
    const ML act = (zl > 1e-6) & (ul >= 0) & (vl >= 0) & (ul < W) & (vl < H);
    if (!any(act)) continue;
    const VD us = zero_unless(act, ul), vs = zero_unless(act, vl);
    const VI xi = to_int(us), yi = to_int(vs);
    const VI tile = (yi >> 3) * tx + (xi >> 3);
    const ML flags = reinterpret_cast<ML>(gather(tile_bits, tile * 2 + 1) >> 32);
    // Inside the hair (and the person) every bilinear read is zero: no depth test needed.
    constexpr long long both = FitViewIndex::kMaskZero | FitViewIndex::kSilhouetteZero;
    const ML need = act & ((flags & both) != both);
    if (!any(need)) continue;
    // Bilinear on pixel centres, clamped at the border.
    const VD xc = vmin(vmax(us - 0.5, splat(0.0)), W - 1.0);
    const VD yc = vmin(vmax(vs - 0.5, splat(0.0)), H - 1.0);
    VI x0 = to_int(xc), y0 = to_int(yc);
    x0 = x0 < wm2 ? x0 : wm2;
    y0 = y0 < hm2 ? y0 : hm2;
    const VD ax = xc - to_double(x0), ay = yc - to_double(y0);
    // The footprint's corners are (x0, y0) and (x0 + 1, y0 + 1): views are at least 2 x 2
    // pixels, so each row's two corners are one 8-byte read.
    const VI r0 = y0 * width + x0, r1 = r0 + width;
    // The hair mask's distances are read before the depth test decides between them and the
    // silhouette's (points hidden behind the head are few), so the reads overlap.
    const ML may_m = need & ((flags & FitViewIndex::kMaskZero) == 0);
    VD d00, d10, d01, d11;
    {
      const VI m = __builtin_convertvector(may_m, VI);
      const float* f = view.mask_distance;
      gather_pair_as_double(f, m & r0, &d00, &d10);
      gather_pair_as_double(f, m & r1, &d01, &d11);
    }
    // Where the tile has no depth every point is seen.
    ML seen = need;
    const ML deep = need & ((flags & FitViewIndex::kNoDepth) == 0);
    if (any(deep)) seen = ~deep | (zl <= depth_at(view, xi, yi) + view.tolerance);
    const ML use_m = may_m & seen;
    const ML use_s = need & ~seen & ((flags & FitViewIndex::kSilhouetteZero) == 0);
    const ML use = use_m | use_s;
    if (!any(use)) continue;
    if (any(use_s)) {
      const VI m = __builtin_convertvector(use_s, VI);
      const float* f = view.silhouette_distance;
      VD s00, s10, s01, s11;
      gather_pair_as_double(f, m & r0, &s00, &s10);
      gather_pair_as_double(f, m & r1, &s01, &s11);
      d00 = use_s ? s00 : d00;
      d10 = use_s ? s10 : d10;
      d01 = use_s ? s01 : d01;
      d11 = use_s ? s11 : d11;
    }
    const ML nz = use & ((d00 != 0) | (d10 != 0) | (d01 != 0) | (d11 != 0));
    if (!any(nz)) continue;
    const VD D = (1 - ay) * ((1 - ax) * d00 + ax * d10) + ay * ((1 - ax) * d01 + ax * d11);
    sum += zero_unless(nz, D * D);
    if (!grad) continue;
    // Clamped coordinates have no derivative along the clamped axis.
    const ML free_x = (us - 0.5 > 0) & (us - 0.5 < W - 1.0);
    const ML free_y = (vs - 0.5 > 0) & (vs - 0.5 < H - 1.0);
    const VD dDx = zero_unless(free_x, (1 - ay) * (d10 - d00) + ay * (d11 - d01));
    const VD dDy = zero_unless(free_y, (1 - ax) * (d01 - d00) + ax * (d11 - d10));
    const VD g = zero_unless(nz, view.mask_gradient * D);
    store(gu + l, load(gu + l) + g * dDx);
    store(gv + l, load(gv + l) + g * dDy);
    touched = true;
  }
  *mask_sum += view.mask_k2 * hsum(sum);
  return touched;
}

// The orientation term's first pass: each segment's sample index (times 3) in sc.sample_at, -1
// where none, through the tile table and the depth test; sc.group_has marks the groups of
// lanes with any. With a gradient it also clears the segments' sc.su, sc.sv.
[[gnu::always_inline]] inline void find_segment_samples(const ImageJob& job, const ImageView& view,
                                                        int L, ImageScratch& sc) {
  const double* u = sc.u.data();
  const double* v = sc.v.data();
  const double* z = sc.z.data();
  const std::uint8_t* weighted_chunk = sc.weighted_chunk.data();
  int* sample_at = sc.sample_at.data();
  std::uint8_t* group_has = sc.group_has.data();
  double* su = sc.su.data();
  double* sv = sc.sv.data();
  const std::uint64_t* tile_bits = reinterpret_cast<const std::uint64_t*>(view.tiles);
  const int tx = view.tiles_x;
  const bool grad = job.gradient != nullptr;
  const VD W = splat(static_cast<double>(view.width)), H = splat(static_cast<double>(view.height));
  const VI none = VI{} - 1;
  for (int j = 0; j + 1 < L; j += N) {
    group_has[j / N] = 0;
    if (grad) {
      store(su + j + 1, splat(0.0));
      store(sv + j + 1, splat(0.0));
    }
    if (!weighted_chunk[j / kChunk]) continue;
    const VD z0 = load(z + j), z1 = load(z + j + 1);
    const VD u0 = load(u + j), u1 = load(u + j + 1), v0 = load(v + j), v1 = load(v + j + 1);
    const VD mx = 0.5 * (u0 + u1), my = 0.5 * (v0 + v1);
    ML has = (z0 > 1e-6) & (z1 > 1e-6) & (mx >= 0) & (my >= 0) & (mx < W) & (my < H);
    if (!any(has)) continue;
    const VI xi = to_int(zero_unless(has, mx)), yi = to_int(zero_unless(has, my));
    const VI tile = (yi >> 3) * tx + (xi >> 3);
    const VU bit = __builtin_convertvector(((yi & 7) << 3) | (xi & 7), VU);
    const VU weighted = gather(tile_bits, tile * 2);
    // The weight bit first: it lives in a small table, the depth buffer is larger.
    has &= reinterpret_cast<ML>((weighted >> bit) & 1) != 0;
    if (!any(has)) continue;
    const VU meta = gather(tile_bits, tile * 2 + 1);  // first | flags << 32
    const ML deep = has & (reinterpret_cast<ML>((meta >> 32) & FitViewIndex::kNoDepth) == 0);
    if (any(deep)) has &= ~deep | ~(0.5 * (z0 + z1) > depth_at(view, xi, yi) + view.tolerance);
    const VD dx = u1 - u0, dy = v1 - v0;
    has &= dx * dx + dy * dy > 1e-12;
    if (!any(has)) continue;
    const VU below = weighted & (((VU{} + 1) << bit) - 1);
    const VI first = __builtin_convertvector(meta & 0xffffffffu, VI);
    const VI at = (first + __builtin_convertvector(popcount(below), VI)) * 3;
    const VI lanes = __builtin_convertvector(has, VI);
    const VI kept = (lanes & at) | (~lanes & none);
    std::memcpy(sample_at + j, &kept, sizeof(kept));
    group_has[j / N] = 1;
  }
}

// The orientation term's second pass: reads the samples found and adds the sum to
// *orientation_sum; with a gradient, per segment j its contributions to dE/du and dE/dv of
// point j + 1 (minus those of point j) at index j + 1 of sc.su, sc.sv, so that lanes never add
// to the same point. True when any segment has a gradient.
[[gnu::always_inline]] inline bool add_segment_orientations(const ImageJob& job,
                                                            const ImageView& view, int L,
                                                            ImageScratch& sc,
                                                            double* orientation_sum) {
  const double* u = sc.u.data();
  const double* v = sc.v.data();
  const int* sample_at = sc.sample_at.data();
  const std::uint8_t* group_has = sc.group_has.data();
  double* su = sc.su.data();
  double* sv = sc.sv.data();
  const bool grad = job.gradient != nullptr;
  VD sum = splat(0.0);
  bool any_segment = false;
  const float* samples = reinterpret_cast<const float*>(view.samples);
  for (int j = 0; j + 1 < L; j += N) {
    if (!group_has[j / N]) continue;
    VI at;
    std::memcpy(&at, sample_at + j, sizeof(at));
    const VI lanes = at >= 0;
    const ML has = widen(lanes);
    const VI idx = lanes & at;
    VD w, sa;
    gather_pair_as_double(samples, idx, &w, &sa);
    w = zero_unless(has, w);
    const VD ca = gather_as_double(samples, idx + 2);
    const VD dx = load(u + j + 1) - load(u + j), dy = load(v + j + 1) - load(v + j);
    // sin and cos of (projected angle - map angle), times |d|.
    const VD delta = periodic_atan(dx * ca - dy * sa, dy * ca + dx * sa);
    sum += w * vabs(delta);
    if (!grad) continue;
    const VD r2 = dx * dx + dy * dy;
    const VD sign = zero_unless(delta > 0, splat(1.0)) - zero_unless(delta < 0, splat(1.0));
    const VD g = zero_unless(has, view.orientation_gradient * w * sign / (has ? r2 : 1.0));
    store(su + j + 1, g * dy);
    store(sv + j + 1, -g * dx);
    any_segment = true;
  }
  *orientation_sum += hsum(sum);
  return any_segment;
}

// The segments' contributions (sc.su, sc.sv) added to their end points' dE/du and dE/dv.
[[gnu::always_inline]] inline void spread_segment_gradients(int L, ImageScratch& sc) {
  double* gu = sc.gu.data();
  double* gv = sc.gv.data();
  double* su = sc.su.data();
  double* sv = sc.sv.data();
  // No segment ends before the first point or after the last one.
  su[0] = sv[0] = 0;
  for (int l = L; l <= (L + N - 1) / N * N; ++l) su[l] = sv[l] = 0;
  for (int l = 0; l < L; l += N) {
    store(gu + l, load(gu + l) + (load(su + l) - load(su + l + 1)));
    store(gv + l, load(gv + l) + (load(sv + l) - load(sv + l + 1)));
  }
}

// dE/du, dE/dv (cleared as they are read) to the camera point, then to the world (R^T), added to
// (gx, gy, gz).
[[gnu::always_inline]] inline void chain_to_world(const ImageView& view, int L, ImageScratch& sc,
                                                  double* gx, double* gy, double* gz) {
  const double* u = sc.u.data();
  const double* v = sc.v.data();
  const double* iz = sc.iz.data();
  double* gu = sc.gu.data();
  double* gv = sc.gv.data();
  const double* r = view.r;
  for (int l = 0; l < L; l += N) {
    const VD a = load(gu + l), b = load(gv + l);
    const ML m = (a != 0) | (b != 0);
    if (!any(m)) continue;
    store(gu + l, splat(0.0));
    store(gv + l, splat(0.0));
    const VD i = zero_unless(m, load(iz + l));
    const VD cx = a * view.fx * i, cy = b * view.fy * i;
    const VD cz = -(a * (load(u + l) - view.cx) + b * (load(v + l) - view.cy)) * i;
    store(gx + l, load(gx + l) + (r[0] * cx + r[3] * cy + r[6] * cz));
    store(gy + l, load(gy + l) + (r[1] * cx + r[4] * cy + r[7] * cz));
    store(gz + l, load(gz + l) + (r[2] * cx + r[5] * cy + r[8] * cz));
  }
}

// Adds the strand's orientation and mask sums in `view` to *orientation_sum and *mask_sum
// and, when job.gradient is set, their gradients to (gx, gy, gz). Points and gradients are
// the strand's L values of the block's structure-of-arrays, padded to a multiple of N.
inline void strand_in_view(const ImageJob& job, const ImageView& view, const double* px,
                           const double* py, const double* pz, double* gx, double* gy, double* gz,
                           ImageScratch& sc, double* orientation_sum, double* mask_sum) {
  const int L = job.L;
  project_points(view, L, px, py, pz, sc);
  const OpenTerms open = mark_open_chunks(job, view, L, sc);
  bool touched = false;
  if (open.mask) touched = add_mask_term(job, view, L, sc, mask_sum);
  if (open.orientation) {
    // Two passes: the first finds each segment's sample (through the tile table and the depth
    // test), the second reads the samples and does the arithmetic. The second pass's reads
    // depend on no branch taken on table data, so the reads of successive groups overlap.
    find_segment_samples(job, view, L, sc);
    if (add_segment_orientations(job, view, L, sc, orientation_sum)) {
      spread_segment_gradients(L, sc);
      touched = true;
    }
  }
  if (touched) chain_to_world(view, L, sc, gx, gy, gz);
}

// Every view for the strands job.order[range], in blocks of kImageBlock strands.
inline void image_range(const ImageJob& job, Eigen::Index begin, Eigen::Index end) {
  const int L = job.L;
  const int Lp = (L + N - 1) / N * N;
  const std::size_t span = static_cast<std::size_t>(Lp) * kImageBlock;
  std::vector<double> soa(6 * span, 0.0);
  double *bx = soa.data(), *by = bx + span, *bz = by + span;
  double *gx = bz + span, *gy = gx + span, *gz = gy + span;
  ImageScratch scratch(L + 2 * N + 2);
  const double* P = job.points->data();
  for (Eigen::Index b = begin; b < end; b += kImageBlock) {
    const Eigen::Index e = std::min(b + kImageBlock, end);
    for (Eigen::Index s = b; s < e; ++s) {
      const std::size_t o = static_cast<std::size_t>(s - b) * Lp;
      const double* p = P + 3 * job.order[s] * L;
      for (int l = 0; l < L; ++l) {
        bx[o + l] = p[3 * l];
        by[o + l] = p[3 * l + 1];
        bz[o + l] = p[3 * l + 2];
      }
    }
    if (job.gradient) std::fill(gx, gx + 3 * span, 0.0);
    for (const ImageView& view : job.views) {
      if (job.stopped->load(std::memory_order_relaxed)) return;
      if (job.cancel && job.cancel->load(std::memory_order_relaxed)) {
        job.stopped->store(true, std::memory_order_relaxed);
        return;
      }
      for (Eigen::Index s = b; s < e; ++s) {
        const std::size_t o = static_cast<std::size_t>(s - b) * Lp;
        strand_in_view(job, view, bx + o, by + o, bz + o, gx + o, gy + o, gz + o, scratch,
                       &job.part_o[job.order[s]], &job.part_m[job.order[s]]);
      }
    }
    if (!job.gradient) continue;
    for (Eigen::Index s = b; s < e; ++s) {
      const std::size_t o = static_cast<std::size_t>(s - b) * Lp;
      double* g = job.gradient->data() + 3 * job.order[s] * L;
      for (int l = 0; l < L; ++l) {
        g[3 * l] += gx[o + l];
        g[3 * l + 1] += gy[o + l];
        g[3 * l + 2] += gz[o + l];
      }
    }
  }
}
