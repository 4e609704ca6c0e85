#include "core/fit/adam.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

namespace ss::fit {

// Compiled with -fno-math-errno and -ffp-contract=off (CMakeLists.txt), so that the square
// roots vectorise and nothing is fused, and once per instruction set: the divisions and roots of
// the three million offsets of a full fit dominate this loop. Vector division and square root
// round as the scalar ones do.
namespace {

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void adam_range(
    const AdamStep& a, const double* g, double* m, double* v, double* x, std::size_t n) {
  const double b1 = a.beta1, b2 = a.beta2, c1 = 1 - a.beta1, c2 = 1 - a.beta2;
  const double step = a.step, bias1 = a.bias1, bias2 = a.bias2, eps = a.epsilon;
  const double scale = a.gradient_scale;
  for (std::size_t e = 0; e < n; ++e) {
    const double ge = scale * g[e];
    m[e] = b1 * m[e] + c1 * ge;
    v[e] = b2 * v[e] + c2 * ge * ge;
    x[e] -= step * (m[e] / bias1) / (std::sqrt(v[e] / bias2) + eps);
  }
}

}  // namespace

void adam_update(const AdamStep& a, const double* g, double* m, double* v, double* x,
                 std::size_t n) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const auto& r) {
    const std::size_t b = r.begin();
    adam_range(a, g + b, m + b, v + b, x + b, r.end() - b);
  });
}

}  // namespace ss::fit
