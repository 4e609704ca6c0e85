#pragma once
// Small deterministic random numbers for the synthetic scene. Everything here is defined bit for
// bit (splitmix64 and integer-to-float conversions), so generated data does not depend on the
// standard library's distributions or on how work is split between threads.
#include <cstdint>

namespace ss::synthetic {

// One step of splitmix64 on a state; returns the mixed output and advances the state.
inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Mixes a seed and a stream index into one well-separated state, so streams (seed, i) and
// (seed, i + 1) share nothing visible.
inline std::uint64_t mix_stream(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t s = seed ^ 0x6a09e667f3bcc909ull;
  const std::uint64_t a = splitmix64(s);
  std::uint64_t t = stream ^ 0xbb67ae8584caa73bull ^ a;
  return splitmix64(t) ^ (a << 1);
}

// A splitmix64 generator with a few bit-exact conversions.
class Rng {
 public:
  explicit Rng(std::uint64_t seed, std::uint64_t stream = 0) : state_(mix_stream(seed, stream)) {}

  std::uint64_t next_u64() { return splitmix64(state_); }
  // Uniform in [0, 1) with 24 random bits.
  float uniform() { return static_cast<float>(next_u64() >> 40) * (1.0f / 16777216.0f); }
  // Uniform in [lo, hi).
  float uniform(float lo, float hi) { return lo + (hi - lo) * uniform(); }
  // Uniform in [0, 1) with 53 random bits.
  double uniform_double() {
    return static_cast<double>(next_u64() >> 11) * (1.0 / 9007199254740992.0);
  }
  // Uniform in [-1, 1).
  float symmetric() { return 2.0f * uniform() - 1.0f; }

 private:
  std::uint64_t state_;
};

}  // namespace ss::synthetic
