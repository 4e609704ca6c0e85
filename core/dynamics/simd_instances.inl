// The dynamics kernels compiled once per instruction set: SS_KERNELS names the kernel file to
// include (for example "core/dynamics/guide_kernels.inl"). It lands in namespace lanes4 (SSE2,
// the x86-64 baseline), lanes8 (AVX2) and lanes8x (eight lanes again, with AVX-512VL's 32
// registers, so the kernels' many live values are not spilled); the caller picks one from the
// CPU. Each gets the shared vector helpers (core/simd/lanes.inl); the kernels work on their float
// lanes (VF, masks MF, kFloatLanes of them). No path fuses a multiply-add (the SSE2 and AVX2
// targets have none, AVX-512's contraction is turned off, SS_SIMD_FMA is 0), so every path rounds
// each lane alike (and like the scalar code). Expects <immintrin.h>, <cstdint>, <cstring>
// and what the kernels use to be included already. No include guard.
#ifndef SS_KERNELS
#error "define SS_KERNELS before including simd_instances.inl"
#endif

namespace lanes4 {
namespace {
#define SS_SIMD_BYTES 16
#define SS_SIMD_FMA 0
#include "core/simd/lanes.inl"
// (the kernels use the lanes above)
#include "core/dynamics/collider_lanes.inl"
#include SS_KERNELS
#undef SS_SIMD_FMA
#undef SS_SIMD_BYTES
}  // namespace
}  // namespace lanes4

#pragma GCC push_options
#pragma GCC target("avx2")
namespace lanes8 {
namespace {
#define SS_SIMD_BYTES 32
#define SS_SIMD_FMA 0
#include "core/simd/lanes.inl"
// (the kernels use the lanes above)
#include "core/dynamics/collider_lanes.inl"
#include SS_KERNELS
#undef SS_SIMD_FMA
#undef SS_SIMD_BYTES
}  // namespace
}  // namespace lanes8
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx2,avx512f,avx512vl,avx512dq,avx512bw")
#pragma GCC optimize("fp-contract=off")
namespace lanes8x {
namespace {
#define SS_SIMD_BYTES 32
#define SS_SIMD_FMA 0
#include "core/simd/lanes.inl"
// (the kernels use the lanes above)
#include "core/dynamics/collider_lanes.inl"
#include SS_KERNELS
#undef SS_SIMD_FMA
#undef SS_SIMD_BYTES
}  // namespace
}  // namespace lanes8x
#pragma GCC pop_options
