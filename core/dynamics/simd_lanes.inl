// SIMD lanes for the dynamics kernels, included inside a namespace once per instruction set with
// SS_LANES defined: 4 (SSE2, the x86-64 baseline) or 8 (AVX2, under #pragma GCC target). GCC
// vector extensions carry the arithmetic, comparisons and selects; square roots and min/max use
// the intrinsics of the set. No include guard: it is meant to be included more than once.
// Expects <immintrin.h>, <cstdint> and <cstring> to be included already.

inline constexpr int kWidth = SS_LANES;
typedef float V __attribute__((vector_size(4 * SS_LANES)));
typedef std::int32_t M __attribute__((vector_size(4 * SS_LANES)));  // lane masks: -1 / 0
typedef float V4 __attribute__((vector_size(16)));
typedef std::int32_t M4 __attribute__((vector_size(16)));

inline V splat(float v) {
  return V{} + v;
}
inline V load(const float* p) {
  V v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
inline void store(float* p, V v) {
  std::memcpy(p, &v, sizeof(v));
}
// m ? a : b per lane.
inline V select(M m, V a, V b) {
  return m ? a : b;
}
inline M select_int(M m, M a, M b) {
  return m ? a : b;
}

// p[idx[l]] per lane.
#if SS_LANES == 8
inline V gather(const float* p, M idx) {
  return _mm256_i32gather_ps(p, reinterpret_cast<__m256i>(idx), 4);
}
#else
inline V gather(const float* p, M idx) {
  return V{p[idx[0]], p[idx[1]], p[idx[2]], p[idx[3]]};
}
#endif

#if SS_LANES == 8
inline V vsqrt(V v) {
  return _mm256_sqrt_ps(v);
}
inline V vmax(V a, V b) {
  return _mm256_max_ps(a, b);
}
inline V vmin(V a, V b) {
  return _mm256_min_ps(a, b);
}
#elif SS_LANES == 4
inline V vsqrt(V v) {
  return _mm_sqrt_ps(v);
}
inline V vmax(V a, V b) {
  return _mm_max_ps(a, b);
}
inline V vmin(V a, V b) {
  return _mm_min_ps(a, b);
}
#else
#error "SS_LANES must be 4 or 8"
#endif
inline V vabs(V v) {
  return select(v < 0.0f, -v, v);
}
// True when any lane of the mask is set.
#if SS_LANES == 8
inline bool any(M m) {
  return _mm256_movemask_ps(reinterpret_cast<__m256>(m)) != 0;
}
#else
inline bool any(M m) {
  return _mm_movemask_ps(reinterpret_cast<__m128>(m)) != 0;
}
#endif

// (v0, v0 + v1, v0 + v1 + v2, ...).
inline V prefix_sum(V v) {
  const V zero = splat(0.0f);
#if SS_LANES == 8
  v += __builtin_shuffle(v, zero, M{8, 0, 1, 2, 3, 4, 5, 6});
  v += __builtin_shuffle(v, zero, M{8, 8, 0, 1, 2, 3, 4, 5});
  v += __builtin_shuffle(v, zero, M{8, 8, 8, 8, 0, 1, 2, 3});
#else
  v += __builtin_shuffle(v, zero, M{4, 0, 1, 2});
  v += __builtin_shuffle(v, zero, M{4, 4, 0, 1});
#endif
  return v;
}
// Every lane the last one's value.
inline V broadcast_last(V v) {
#if SS_LANES == 8
  return __builtin_shuffle(v, M{7, 7, 7, 7, 7, 7, 7, 7});
#else
  return __builtin_shuffle(v, M{3, 3, 3, 3});
#endif
}
// Four points (x, y, z) as 12 consecutive floats x0 y0 z0 x1 y1 z1 ...
inline void store_interleaved4(float* p, V4 x, V4 y, V4 z) {
  const V4 xy_lo = __builtin_shuffle(x, y, M4{0, 4, 1, 5});   // x0 y0 x1 y1
  const V4 xy_hi = __builtin_shuffle(x, y, M4{2, 6, 3, 7});   // x2 y2 x3 y3
  const V4 yz = __builtin_shuffle(y, z, M4{1, 5, 1, 5});      // y1 z1 y1 z1
  const V4 a = __builtin_shuffle(xy_lo, z, M4{0, 1, 4, 2});   // x0 y0 z0 x1
  const V4 b = __builtin_shuffle(yz, xy_hi, M4{0, 1, 4, 5});  // y1 z1 x2 y2
  const V4 c = __builtin_shuffle(z, xy_hi, M4{2, 6, 7, 3});   // z2 x3 y3 z3
  std::memcpy(p, &a, 16);
  std::memcpy(p + 4, &b, 16);
  std::memcpy(p + 8, &c, 16);
}
// kWidth points (x, y, z) as 3 kWidth consecutive floats.
inline void store_interleaved(float* p, V x, V y, V z) {
#if SS_LANES == 8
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
// The first `valid` (1..kWidth) points of a row, interleaved.
inline void store_row(float* p, V x, V y, V z, int valid) {
  if (valid == kWidth) {
    store_interleaved(p, x, y, z);
    return;
  }
  for (int k = 0; k < valid; ++k) {
    p[3 * k] = x[k];
    p[3 * k + 1] = y[k];
    p[3 * k + 2] = z[k];
  }
}
