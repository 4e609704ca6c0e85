// The vector helpers of the hot loops (orientation, fit, dynamics), included inside a namespace
// once per instruction set, after the includer's `#pragma GCC target`, with two macros set:
//   SS_SIMD_BYTES  the vector width in bytes: 16 (SSE2), 32 (AVX2, or AVX-512VL's 256-bit
//                  registers) or 64 (AVX-512);
//   SS_SIMD_FMA    1 when the target fuses multiply-adds and fmadd should use them, else 0.
// In C++ the pragma does not update the predefined macros (__AVX2__, __FMA__, ...), hence the
// two macros. GCC vector extensions carry the arithmetic, comparisons and selects; square roots,
// gathers, masks and popcounts use the intrinsics of the set. No include guard: it is meant to be
// included more than once. Expects <immintrin.h>, <cstdint> and <cstring> to be included already.
#if !defined(SS_SIMD_BYTES) || !defined(SS_SIMD_FMA)
#error "define SS_SIMD_BYTES and SS_SIMD_FMA before including core/simd/lanes.inl"
#endif
#if SS_SIMD_BYTES != 16 && SS_SIMD_BYTES != 32 && SS_SIMD_BYTES != 64
#error "SS_SIMD_BYTES must be 16, 32 or 64"
#endif

inline constexpr int kFloatLanes = SS_SIMD_BYTES / 4;
inline constexpr int kDoubleLanes = SS_SIMD_BYTES / 8;
typedef float VF __attribute__((vector_size(SS_SIMD_BYTES)));
typedef std::int32_t MF __attribute__((vector_size(SS_SIMD_BYTES)));  // float lane masks: -1 / 0
typedef double VD __attribute__((vector_size(SS_SIMD_BYTES)));
typedef long long ML __attribute__((vector_size(SS_SIMD_BYTES)));  // double lane masks: -1 / 0
typedef unsigned long long VU __attribute__((vector_size(SS_SIMD_BYTES)));
typedef int VI __attribute__((vector_size(SS_SIMD_BYTES / 2)));  // one int per double lane
typedef float VF4 __attribute__((vector_size(16)));
typedef std::int32_t MF4 __attribute__((vector_size(16)));

// ---- every lane alike, in float and in double ----

// x in every lane, computed as 0 + x: a negative zero becomes +0 (the form the dynamics and fit
// kernels were verified with; for a value that varies in a hot loop it costs an add).
inline VF splat(float x) {
  return VF{} + x;
}
inline VD splat(double x) {
  return VD{} + x;
}
// x in every lane as it is (a negative zero stays negative): one broadcast instruction.
#if SS_SIMD_BYTES == 64
inline VF broadcast(float x) {
  return _mm512_set1_ps(x);
}
inline VD broadcast(double x) {
  return _mm512_set1_pd(x);
}
#elif SS_SIMD_BYTES == 32
inline VF broadcast(float x) {
  return _mm256_set1_ps(x);
}
inline VD broadcast(double x) {
  return _mm256_set1_pd(x);
}
#else
inline VF broadcast(float x) {
  return _mm_set1_ps(x);
}
inline VD broadcast(double x) {
  return _mm_set1_pd(x);
}
#endif
// Unaligned loads and stores (memcpy compiles to one vector move).
inline VF load(const float* p) {
  VF v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
inline VD load(const double* p) {
  VD v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
inline void store(float* p, VF v) {
  std::memcpy(p, &v, sizeof(v));
}
inline void store(double* p, VD v) {
  std::memcpy(p, &v, sizeof(v));
}
// m ? a : b per lane.
inline VF select(MF m, VF a, VF b) {
  return m ? a : b;
}
inline MF select(MF m, MF a, MF b) {
  return m ? a : b;
}
inline VD select(ML m, VD a, VD b) {
  return m ? a : b;
}
// x where m is set, +0 elsewhere.
inline VF zero_unless(MF m, VF x) {
  return reinterpret_cast<VF>(m & reinterpret_cast<MF>(x));
}
inline VD zero_unless(ML m, VD x) {
  return reinterpret_cast<VD>(m & reinterpret_cast<ML>(x));
}
// a < b ? a : b and a > b ? a : b per lane (b when either is NaN or both are zeros), which is what
// the min and max instructions do: as those intrinsics for floats, as the comparison for doubles
// (the forms the dynamics, orientation and fit kernels were tuned with).
#if SS_SIMD_BYTES == 64
// maskz forms: GCC 12 warns about the undefined pass-through of _mm512_min_ps / _max_ps.
inline VF vmin(VF a, VF b) {
  return _mm512_maskz_min_ps(0xFFFF, a, b);
}
inline VF vmax(VF a, VF b) {
  return _mm512_maskz_max_ps(0xFFFF, a, b);
}
#elif SS_SIMD_BYTES == 32
inline VF vmin(VF a, VF b) {
  return _mm256_min_ps(a, b);
}
inline VF vmax(VF a, VF b) {
  return _mm256_max_ps(a, b);
}
#else
inline VF vmin(VF a, VF b) {
  return _mm_min_ps(a, b);
}
inline VF vmax(VF a, VF b) {
  return _mm_max_ps(a, b);
}
#endif
inline VD vmin(VD a, VD b) {
  return a < b ? a : b;
}
inline VD vmax(VD a, VD b) {
  return a > b ? a : b;
}
// |x|: the sign bit cleared.
inline VF vabs(VF x) {
  return reinterpret_cast<VF>(reinterpret_cast<MF>(x) & 0x7fffffff);
}
inline VD vabs(VD x) {
  return reinterpret_cast<VD>(reinterpret_cast<ML>(x) & 0x7fffffffffffffffLL);
}

#if SS_SIMD_BYTES == 64
inline VF vsqrt(VF v) {  // maskz: no undefined pass-through (GCC 12 warns about it)
  return _mm512_maskz_sqrt_ps(0xFFFF, v);
}
#elif SS_SIMD_BYTES == 32
inline VF vsqrt(VF v) {
  return _mm256_sqrt_ps(v);
}
#else
inline VF vsqrt(VF v) {
  return _mm_sqrt_ps(v);
}
#endif

// a b + c: rounded once where the target fuses (SS_SIMD_FMA), else twice. Plain a * b + c is
// never contracted (the project builds without fp-contract), so this is the only fused form.
#if SS_SIMD_FMA && SS_SIMD_BYTES == 64
inline VF fmadd(VF a, VF b, VF c) {
  return _mm512_fmadd_ps(a, b, c);
}
#elif SS_SIMD_FMA && SS_SIMD_BYTES == 32
inline VF fmadd(VF a, VF b, VF c) {
  return _mm256_fmadd_ps(a, b, c);
}
#elif SS_SIMD_FMA
inline VF fmadd(VF a, VF b, VF c) {
  return _mm_fmadd_ps(a, b, c);
}
#else
inline VF fmadd(VF a, VF b, VF c) {
  return a * b + c;
}
#endif

// True when any lane of the mask is set.
#if SS_SIMD_BYTES == 64
inline bool any(MF m) {
  return _mm512_movepi32_mask(reinterpret_cast<__m512i>(m)) != 0;
}
inline bool any(ML m) {
  return _mm512_movepi64_mask(reinterpret_cast<__m512i>(m)) != 0;
}
#elif SS_SIMD_BYTES == 32
inline bool any(MF m) {
  return _mm256_movemask_ps(reinterpret_cast<__m256>(m)) != 0;
}
inline bool any(ML m) {
  return _mm256_movemask_pd(reinterpret_cast<__m256d>(m)) != 0;
}
#else
inline bool any(MF m) {
  return _mm_movemask_ps(reinterpret_cast<__m128>(m)) != 0;
}
inline bool any(ML m) {
  return (m[0] | m[1]) != 0;
}
#endif

// ---- conversions between double lanes and their int indices ----

inline VI to_int(VD x) {  // truncation; x finite and within int range
  return __builtin_convertvector(x, VI);
}
inline VD to_double(VI x) {
  return __builtin_convertvector(x, VD);
}
inline ML widen(VI x) {
  return __builtin_convertvector(x, ML);
}

// ---- across the lanes ----

// The smallest and largest lane, by halving.
inline double hmin(VD x) {
#if SS_SIMD_BYTES == 64
  x = vmin(x, __builtin_shufflevector(x, x, 4, 5, 6, 7, 0, 1, 2, 3));
  x = vmin(x, __builtin_shufflevector(x, x, 2, 3, 0, 1, 6, 7, 4, 5));
#elif SS_SIMD_BYTES == 32
  x = vmin(x, __builtin_shufflevector(x, x, 2, 3, 0, 1));
#endif
  return x[0] < x[1] ? x[0] : x[1];
}
inline double hmax(VD x) {
  return -hmin(-x);
}
// Lane 0 + lane 1 + ..., in that order.
inline double hsum(VD v) {
  double s = 0;
  for (int k = 0; k < kDoubleLanes; ++k) s += v[k];
  return s;
}

// ---- table reads ----

// p[idx[l]] per lane. The 16-byte set has no gather instruction.
#if SS_SIMD_BYTES == 64
inline VF gather(const float* p, MF idx) {  // masked: no undefined pass-through
  return _mm512_mask_i32gather_ps(_mm512_setzero_ps(), 0xFFFF, reinterpret_cast<__m512i>(idx), p,
                                  4);
}
#elif SS_SIMD_BYTES == 32
inline VF gather(const float* p, MF idx) {
  return _mm256_i32gather_ps(p, reinterpret_cast<__m256i>(idx), 4);
}
#else
inline VF gather(const float* p, MF idx) {
  return VF{p[idx[0]], p[idx[1]], p[idx[2]], p[idx[3]]};
}
#endif
// Floats read lane by lane into double lanes: the fit's planes are far larger than the caches,
// and on Zen 4 plain loads were measured faster than the vector gather instructions on these
// misses (the mask term 176 -> 139 ms with 32 views).
inline VD gather_as_double(const float* p, VI i) {
  VD d;
  for (int k = 0; k < kDoubleLanes; ++k) d[k] = p[i[k]];
  return d;
}
// p[i] and p[i + 1] per lane, as one 8-byte read each.
inline void gather_pair_as_double(const float* p, VI i, VD* first, VD* second) {
  for (int k = 0; k < kDoubleLanes; ++k) {
    float two[2];
    std::memcpy(two, p + i[k], sizeof(two));
    (*first)[k] = two[0];
    (*second)[k] = two[1];
  }
}
inline VU gather(const std::uint64_t* p, VI i) {
  VU d;
  for (int k = 0; k < kDoubleLanes; ++k) d[k] = p[i[k]];
  return d;
}

// Set bits per 64-bit lane: nibble lookups summed by SAD where the set has byte shuffles.
#if SS_SIMD_BYTES == 64
inline VU popcount(VU x) {
  const __m512i v = reinterpret_cast<__m512i>(x);
  const __m512i lut = _mm512_set4_epi32(0x04030302, 0x03020201, 0x03020201, 0x02010100);
  const __m512i low = _mm512_set1_epi8(0x0f);
  const __m512i lo = _mm512_and_si512(v, low), hi = _mm512_and_si512(_mm512_srli_epi16(v, 4), low);
  const __m512i c = _mm512_add_epi8(_mm512_shuffle_epi8(lut, lo), _mm512_shuffle_epi8(lut, hi));
  return reinterpret_cast<VU>(_mm512_sad_epu8(c, _mm512_setzero_si512()));
}
#elif SS_SIMD_BYTES == 32
inline VU popcount(VU x) {
  const __m256i v = reinterpret_cast<__m256i>(x);
  const __m256i lut = _mm256_setr_epi8(0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4, 0, 1, 1, 2,
                                       1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4);
  const __m256i low = _mm256_set1_epi8(0x0f);
  const __m256i lo = _mm256_and_si256(v, low), hi = _mm256_and_si256(_mm256_srli_epi16(v, 4), low);
  const __m256i c = _mm256_add_epi8(_mm256_shuffle_epi8(lut, lo), _mm256_shuffle_epi8(lut, hi));
  return reinterpret_cast<VU>(_mm256_sad_epu8(c, _mm256_setzero_si256()));
}
#else
inline VU popcount(VU x) {
  return VU{static_cast<unsigned long long>(__builtin_popcountll(x[0])),
            static_cast<unsigned long long>(__builtin_popcountll(x[1]))};
}
#endif

// ---- rows of points (x, y, z) in float lanes; 16 and 32 bytes, the widths that use them ----
#if SS_SIMD_BYTES <= 32

// (v0, v0 + v1, v0 + v1 + v2, ...).
inline VF prefix_sum(VF v) {
  const VF zero = splat(0.0f);
#if SS_SIMD_BYTES == 32
  v += __builtin_shuffle(v, zero, MF{8, 0, 1, 2, 3, 4, 5, 6});
  v += __builtin_shuffle(v, zero, MF{8, 8, 0, 1, 2, 3, 4, 5});
  v += __builtin_shuffle(v, zero, MF{8, 8, 8, 8, 0, 1, 2, 3});
#else
  v += __builtin_shuffle(v, zero, MF{4, 0, 1, 2});
  v += __builtin_shuffle(v, zero, MF{4, 4, 0, 1});
#endif
  return v;
}
// Every lane the last one's value.
inline VF broadcast_last(VF v) {
#if SS_SIMD_BYTES == 32
  return __builtin_shuffle(v, MF{7, 7, 7, 7, 7, 7, 7, 7});
#else
  return __builtin_shuffle(v, MF{3, 3, 3, 3});
#endif
}
// Four points (x, y, z) as 12 consecutive floats x0 y0 z0 x1 y1 z1 ...
inline void store_interleaved4(float* p, VF4 x, VF4 y, VF4 z) {
  const VF4 xy_lo = __builtin_shuffle(x, y, MF4{0, 4, 1, 5});   // x0 y0 x1 y1
  const VF4 xy_hi = __builtin_shuffle(x, y, MF4{2, 6, 3, 7});   // x2 y2 x3 y3
  const VF4 yz = __builtin_shuffle(y, z, MF4{1, 5, 1, 5});      // y1 z1 y1 z1
  const VF4 a = __builtin_shuffle(xy_lo, z, MF4{0, 1, 4, 2});   // x0 y0 z0 x1
  const VF4 b = __builtin_shuffle(yz, xy_hi, MF4{0, 1, 4, 5});  // y1 z1 x2 y2
  const VF4 c = __builtin_shuffle(z, xy_hi, MF4{2, 6, 7, 3});   // z2 x3 y3 z3
  std::memcpy(p, &a, 16);
  std::memcpy(p + 4, &b, 16);
  std::memcpy(p + 8, &c, 16);
}
// kFloatLanes points (x, y, z) as 3 kFloatLanes consecutive floats.
inline void store_interleaved(float* p, VF x, VF y, VF z) {
#if SS_SIMD_BYTES == 32
  store_interleaved4(p, __builtin_shufflevector(x, x, 0, 1, 2, 3),
                     __builtin_shufflevector(y, y, 0, 1, 2, 3),
                     __builtin_shufflevector(z, z, 0, 1, 2, 3));
  store_interleaved4(p + 12, __builtin_shufflevector(x, x, 4, 5, 6, 7),
                     __builtin_shufflevector(y, y, 4, 5, 6, 7),
                     __builtin_shufflevector(z, z, 4, 5, 6, 7));
#else
  store_interleaved4(p, x, y, z);
#endif
}
// The first `valid` (1..kFloatLanes) points of a row, interleaved.
inline void store_row(float* p, VF x, VF y, VF z, int valid) {
  if (valid == kFloatLanes) {
    store_interleaved(p, x, y, z);
    return;
  }
  for (int k = 0; k < valid; ++k) {
    p[3 * k] = x[k];
    p[3 * k + 1] = y[k];
    p[3 * k + 2] = z[k];
  }
}

#endif  // SS_SIMD_BYTES <= 32
