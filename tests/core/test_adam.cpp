// The Adam update: its first step, convergence on a quadratic, and independence of the split
// into tasks and of the thread count.
#include "core/fit/adam.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <vector>

namespace ss::fit {
namespace {

TEST(Adam, FirstStepMovesByTheStepAgainstTheGradientSign) {
  // After one step m̂ = g and v̂ = g², so x moves by step * g / (|g| + ε).
  const std::vector<double> g = {2.0, -0.5, 1e-3, 0.0};
  std::vector<double> m(g.size(), 0.0), v(g.size(), 0.0), x(g.size(), 1.0);
  AdamStep a;
  a.step = 0.01;
  a.bias1 = 1 - a.beta1;
  a.bias2 = 1 - a.beta2;
  adam_update(a, g.data(), m.data(), v.data(), x.data(), g.size());
  for (std::size_t e = 0; e < g.size(); ++e) {
    EXPECT_NEAR(m[e], 0.1 * g[e], 1e-15);
    EXPECT_NEAR(v[e], 0.001 * g[e] * g[e], 1e-15);
    EXPECT_NEAR(x[e], 1.0 - 0.01 * g[e] / (std::abs(g[e]) + 1e-8), 1e-14) << e;
  }
}

TEST(Adam, ScaledGradientAndBiasCorrectionAsDefined) {
  // Two steps with a constant gradient scaled by 3, against the formulas written out.
  AdamStep a;
  a.step = 0.002;
  a.gradient_scale = 3;
  const double g = 0.25, ge = 3 * g;
  double m = 0, v = 0, x = 0, mr = 0, vr = 0, xr = 0;
  for (int t = 1; t <= 2; ++t) {
    a.bias1 = 1 - std::pow(a.beta1, t);
    a.bias2 = 1 - std::pow(a.beta2, t);
    adam_update(a, &g, &m, &v, &x, 1);
    mr = 0.9 * mr + 0.1 * ge;
    vr = 0.999 * vr + 0.001 * ge * ge;
    xr -= 0.002 * (mr / a.bias1) / (std::sqrt(vr / a.bias2) + 1e-8);
  }
  EXPECT_NEAR(m, mr, 1e-15);
  EXPECT_NEAR(v, vr, 1e-15);
  EXPECT_NEAR(x, xr, 1e-15);
}

TEST(Adam, ConvergesOnAQuadratic) {
  // E = Σ c_e (x_e - t_e)² / 2 with curvatures over three orders of magnitude.
  const std::size_t n = 1001;  // not a multiple of any vector width
  std::vector<double> c(n), t(n), x(n, 0.0), m(n, 0.0), v(n, 0.0), g(n);
  for (std::size_t e = 0; e < n; ++e) {
    c[e] = std::pow(10.0, -1.0 + 3.0 * static_cast<double>(e) / (n - 1));
    t[e] = std::sin(0.37 * static_cast<double>(e));
  }
  AdamStep a;
  a.step = 0.01;
  for (int it = 1; it <= 3000; ++it) {
    for (std::size_t e = 0; e < n; ++e) g[e] = c[e] * (x[e] - t[e]);
    a.bias1 = 1 - std::pow(a.beta1, it);
    a.bias2 = 1 - std::pow(a.beta2, it);
    adam_update(a, g.data(), m.data(), v.data(), x.data(), n);
  }
  for (std::size_t e = 0; e < n; ++e) EXPECT_NEAR(x[e], t[e], 0.01) << e;
}

TEST(Adam, SameResultForAnySplitAndThreadCount) {
  const std::size_t n = 50003;
  std::vector<double> g(n);
  for (std::size_t e = 0; e < n; ++e) g[e] = std::cos(0.01 * static_cast<double>(e)) - 0.3;
  AdamStep a;
  a.bias1 = 1 - a.beta1;
  a.bias2 = 1 - a.beta2;
  const auto run = [&](int threads, std::size_t split) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    std::vector<double> m(n, 0.0), v(n, 0.0), x(n, 0.5);
    adam_update(a, g.data(), m.data(), v.data(), x.data(), split);
    adam_update(a, g.data() + split, m.data() + split, v.data() + split, x.data() + split,
                n - split);
    return x;
  };
  const std::vector<double> whole = run(1, n);
  EXPECT_EQ(run(2, n), whole);
  EXPECT_EQ(run(2, 7), whole);
  EXPECT_EQ(run(1, 4099), whole);
}

}  // namespace
}  // namespace ss::fit
