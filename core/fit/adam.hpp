#pragma once
// The Adam update (Kingma & Ba 2015) over a flat array of parameters.
#include <cstddef>

namespace ss::fit {

struct AdamStep {
  double beta1 = 0.9, beta2 = 0.999, epsilon = 1e-8;
  double step = 1e-3;           // learning rate, in the units of x
  double bias1 = 1, bias2 = 1;  // 1 - beta1^t and 1 - beta2^t at iteration t (from 1)
  double gradient_scale = 1;    // the gradient is gradient_scale * g
};

// For e in [0, n): m[e] and v[e] (first and second moment, zero before the first step) take the
// gradient_scale * g[e], and x[e] moves by -step * m̂ / (sqrt(v̂) + epsilon), m̂ = m / bias1,
// v̂ = v / bias2. Multithreaded; elementwise, so the result does not depend on the threads.
void adam_update(const AdamStep& a, const double* g, double* m, double* v, double* x,
                 std::size_t n);

}  // namespace ss::fit
