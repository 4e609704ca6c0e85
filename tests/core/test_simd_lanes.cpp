// The shared vector helpers (core/simd/lanes.inl) against scalar results, lane by lane and bit
// for bit, at every instruction set the CPU has: the hot loops of orientation, fit and dynamics
// rely on them rounding as the scalar code does.
#include "core/simd/simd_level.hpp"

#include <gtest/gtest.h>
#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace ss {
namespace {

constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
constexpr float kInfF = std::numeric_limits<float>::infinity();
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// Zeros of both signs, NaN on either side, infinities and values whose products round.
const float kFloatA[16] = {1.5f, -0.0f, 0.0f,     kNanF, 2.0f,   -3.25f, kInfF,  1e-20f,
                           0.1f, -7.0f, 1.0f / 3, 5.0f,  -kInfF, 0.7f,   -1e30f, 9.5f};
const float kFloatB[16] = {2.5f, 0.0f,  -0.0f, 1.0f,  kNanF, -3.25f,  4.0f,  -1e-20f,
                           0.3f, -8.0f, 3.0f,  -5.0f, 1.0f,  0.7001f, 2e30f, -9.5f};
const float kFloatC[16] = {0.25f, 1.0f, -2.0f, 3.0f, 1e-7f, 1e7f, -0.5f, 0.125f,
                           0.2f,  1.1f, 1.0f,  7.0f, -3.0f, 0.9f, 4.0f,  -1.0f};
const double kDoubleA[8] = {1.5, -0.0, 0.0, kNan, 2.0, -3.25, 0.1, -1e300};
const double kDoubleB[8] = {2.5, 0.0, -0.0, 1.0, kNan, -3.25, 0.3, 1e300};
const double kDoubleFinite[8] = {1.75, -2.5, 1e6, -0.9, 3.0, -7.25, 0.0, 12.5};
const int kGatherIndex[16] = {5, 0, 62, 17, 33, 8, 8, 41, 1, 60, 23, 3, 50, 12, 29, 44};

float table_value(int i) {
  return static_cast<float>(i) * 0.37f - 3.0f;
}
std::uint64_t word_value(int i) {
  return 0x9e3779b97f4a7c15ull * static_cast<std::uint64_t>(i + 1);
}
struct Tables {
  float table[64];
  std::uint64_t words[64];
  Tables() {
    for (int i = 0; i < 64; ++i) table[i] = table_value(i), words[i] = word_value(i);
  }
};
const Tables kTables;
const float* const kTable = kTables.table;
const std::uint64_t* const kWords = kTables.words;

// Every lane of every helper at one instruction set, up to 16 float and 8 double lanes.
struct LaneResults {
  int float_lanes = 0, double_lanes = 0;
  bool fused = false, rows = false;
  struct {
    float splat[16], splat_zero[16], broadcast[16], broadcast_zero[16], loaded[16], selected[16],
        zeroed[16], min[16], max[16], abs[16], sqrt[16];
    float fmadd[16], gathered[16], prefix[16], last[16], row_full[48], row_part[48];
    std::int32_t selected_int[16];
    bool any_none, any_last;
  } f{};
  struct {
    double splat[8], splat_zero[8], broadcast[8], broadcast_zero[8], selected[8], zeroed[8], min[8],
        max[8], abs[8], to_double[8];
    double gathered[8], first[8], second[8], hmin, hmax, hsum;
    int to_int[8];
    long long widened[8];
    unsigned long long words[8], popcount[8];
    bool any_none, any_last;
  } d{};
};

namespace sse2 {
#define SS_SIMD_BYTES 16
#define SS_SIMD_FMA 0
#include "core/simd/lanes.inl"
#include "simd_lanes_checks.inl"
#undef SS_SIMD_FMA
#undef SS_SIMD_BYTES
}  // namespace sse2

#pragma GCC push_options
#pragma GCC target("avx2")
namespace avx2 {
#define SS_SIMD_BYTES 32
#define SS_SIMD_FMA 0
#include "core/simd/lanes.inl"
#include "simd_lanes_checks.inl"
#undef SS_SIMD_FMA
#undef SS_SIMD_BYTES
}  // namespace avx2
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx2,fma")
namespace avx2_fma {
#define SS_SIMD_BYTES 32
#define SS_SIMD_FMA 1
#include "core/simd/lanes.inl"
#include "simd_lanes_checks.inl"
#undef SS_SIMD_FMA
#undef SS_SIMD_BYTES
}  // namespace avx2_fma
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq,avx512vl,avx512bw,avx2,fma")
namespace avx512 {
#define SS_SIMD_BYTES 64
#define SS_SIMD_FMA 1
#include "core/simd/lanes.inl"
#include "simd_lanes_checks.inl"
#undef SS_SIMD_FMA
#undef SS_SIMD_BYTES
}  // namespace avx512
#pragma GCC pop_options

// The same value, bit for bit; any NaN matches any NaN (the scalar library may quiet it apart).
template <typename T>
bool same(T got, T want) {
  if (std::isnan(got) && std::isnan(want)) return true;
  return std::memcmp(&got, &want, sizeof(T)) == 0;
}

// The scalar value of every lane of the helpers, compared with what the vectors gave.
void check(const LaneResults& r, const std::string& set) {
  SCOPED_TRACE(set);
  const int nf = r.float_lanes, nd = r.double_lanes;
  for (int l = 0; l < nf; ++l) {
    SCOPED_TRACE("float lane " + std::to_string(l));
    const float a = kFloatA[l], b = kFloatB[l], c = kFloatC[l];
    EXPECT_TRUE(same(r.f.splat[l], kFloatA[0]));
    EXPECT_TRUE(same(r.f.splat_zero[l], 0.0f));  // 0 + x: a negative zero becomes +0
    EXPECT_TRUE(same(r.f.broadcast[l], kFloatA[0]));
    EXPECT_TRUE(same(r.f.broadcast_zero[l], -0.0f));  // copied as it is
    EXPECT_TRUE(same(r.f.loaded[l], a));
    EXPECT_TRUE(same(r.f.selected[l], a < b ? a : c));
    EXPECT_TRUE(same(r.f.zeroed[l], a < b ? c : 0.0f));
    EXPECT_EQ(r.f.selected_int[l], a < b ? 1 : 2);
    EXPECT_TRUE(same(r.f.min[l], a < b ? a : b));
    EXPECT_TRUE(same(r.f.max[l], a > b ? a : b));
    EXPECT_TRUE(same(r.f.abs[l], std::fabs(a)));
    EXPECT_TRUE(same(r.f.sqrt[l], std::sqrt(std::fabs(b))));
    EXPECT_TRUE(same(r.f.fmadd[l], r.fused ? std::fma(a, b, c) : a * b + c));
    EXPECT_TRUE(same(r.f.gathered[l], kTable[kGatherIndex[l]]));
  }
  EXPECT_FALSE(r.f.any_none);
  EXPECT_TRUE(r.f.any_last);
  if (r.rows) {
    // The log-step scan the vectors do: lane l adds lane l - s for s = 1, 2, 4, ...
    std::vector<float> scan(kFloatC, kFloatC + nf);
    for (int s = 1; s < nf; s *= 2) {
      const std::vector<float> before = scan;
      for (int l = s; l < nf; ++l) scan[l] = before[l] + before[l - s];
    }
    for (int l = 0; l < nf; ++l) {
      EXPECT_TRUE(same(r.f.prefix[l], scan[l])) << l;
      EXPECT_TRUE(same(r.f.last[l], kFloatC[nf - 1])) << l;
      const float* lanes[3] = {kFloatA, kFloatB, kFloatC};
      for (int k = 0; k < 3; ++k) {
        EXPECT_TRUE(same(r.f.row_full[3 * l + k], lanes[k][l])) << l;
        if (l < nf - 1) {
          EXPECT_TRUE(same(r.f.row_part[3 * l + k], lanes[k][l])) << l;
        }
      }
    }
  }
  double low = kDoubleFinite[0], high = kDoubleFinite[0], sum = 0;
  for (int l = 0; l < nd; ++l) {
    SCOPED_TRACE("double lane " + std::to_string(l));
    const double x = kDoubleA[l], y = kDoubleB[l], w = kDoubleFinite[l];
    EXPECT_TRUE(same(r.d.splat[l], kDoubleA[0]));
    EXPECT_TRUE(same(r.d.splat_zero[l], 0.0));
    EXPECT_TRUE(same(r.d.broadcast[l], kDoubleA[0]));
    EXPECT_TRUE(same(r.d.broadcast_zero[l], -0.0));
    EXPECT_TRUE(same(r.d.selected[l], x < y ? x : y));
    EXPECT_TRUE(same(r.d.zeroed[l], x < y ? y : 0.0));
    EXPECT_TRUE(same(r.d.min[l], x < y ? x : y));
    EXPECT_TRUE(same(r.d.max[l], x > y ? x : y));
    EXPECT_TRUE(same(r.d.abs[l], std::fabs(x)));
    EXPECT_EQ(r.d.to_int[l], static_cast<int>(w));
    EXPECT_TRUE(same(r.d.to_double[l], static_cast<double>(static_cast<int>(w))));
    EXPECT_EQ(r.d.widened[l], static_cast<long long>(static_cast<int>(w)));
    const int i = kGatherIndex[l];
    EXPECT_TRUE(same(r.d.gathered[l], static_cast<double>(kTable[i])));
    EXPECT_TRUE(same(r.d.first[l], static_cast<double>(kTable[i])));
    EXPECT_TRUE(same(r.d.second[l], static_cast<double>(kTable[i + 1])));
    EXPECT_EQ(r.d.words[l], kWords[i]);
    EXPECT_EQ(r.d.popcount[l], static_cast<unsigned long long>(__builtin_popcountll(kWords[i])));
    low = std::min(low, w);
    high = std::max(high, w);
    sum += w;
  }
  EXPECT_TRUE(same(r.d.hmin, low));
  EXPECT_TRUE(same(r.d.hmax, high));
  EXPECT_TRUE(same(r.d.hsum, sum));
  EXPECT_FALSE(r.d.any_none);
  EXPECT_TRUE(r.d.any_last);
}

TEST(SimdLanes, Sse2MatchesScalar) {
  const LaneResults r = sse2::run_lanes();
  EXPECT_EQ(r.float_lanes, 4);
  EXPECT_EQ(r.double_lanes, 2);
  check(r, "sse2");
}

TEST(SimdLanes, Avx2MatchesScalar) {
  if (detected_simd_level() < SimdLevel::Avx2) GTEST_SKIP() << "no AVX2 + FMA on this CPU";
  const LaneResults plain = avx2::run_lanes(), fused = avx2_fma::run_lanes();
  EXPECT_EQ(plain.float_lanes, 8);
  EXPECT_EQ(fused.double_lanes, 4);
  check(plain, "avx2");
  check(fused, "avx2 + fma");
}

TEST(SimdLanes, Avx512MatchesScalar) {
  if (detected_simd_level() < SimdLevel::Avx512) GTEST_SKIP() << "no AVX-512 on this CPU";
  const LaneResults r = avx512::run_lanes();
  EXPECT_EQ(r.float_lanes, 16);
  EXPECT_EQ(r.double_lanes, 8);
  check(r, "avx512");
}

// The level limits: Best is what the CPU has, and no level above it is granted.
TEST(SimdLanes, EffectiveLevelIsCappedByTheCpu) {
  const SimdLevel have = detected_simd_level();
  EXPECT_EQ(effective_simd_level(SimdLevel::Best), have);
  EXPECT_EQ(effective_simd_level(SimdLevel::Sse2), SimdLevel::Sse2);
  EXPECT_LE(static_cast<int>(effective_simd_level(SimdLevel::Avx512)), static_cast<int>(have));
}

}  // namespace
}  // namespace ss
