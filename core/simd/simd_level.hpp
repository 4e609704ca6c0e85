#pragma once
// Which vector instruction set the hot loops of orientation, fit and dynamics may use. The
// project is compiled for the x86-64 baseline (SSE2); the hot loops are compiled a second and
// third time for AVX2 (+ FMA where the caller wants it) and for AVX-512, and chosen at run time,
// so one binary runs everywhere and uses what the CPU has. core/simd/lanes.inl holds the vector
// helpers those compilations share.
namespace ss {

enum class SimdLevel { Sse2 = 0, Avx2 = 1, Avx512 = 2, Best = 3 };

// The best level this CPU (and OS) supports.
inline SimdLevel detected_simd_level() {
#if defined(__x86_64__) || defined(__i386__)
  static const SimdLevel level = [] {
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
        __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw"))
      return SimdLevel::Avx512;
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return SimdLevel::Avx2;
    return SimdLevel::Sse2;
  }();
  return level;
#else
  return SimdLevel::Sse2;
#endif
}

// `wanted` limited to what the CPU supports (Best means the detected level).
inline SimdLevel effective_simd_level(SimdLevel wanted) {
  const SimdLevel have = detected_simd_level();
  return wanted == SimdLevel::Best || static_cast<int>(wanted) > static_cast<int>(have) ? have
                                                                                        : wanted;
}

}  // namespace ss
