// Fit figures: one iteration (every term with its gradient, the chain to the offsets and the
// Adam step) for 10k strands x 100 points against 32 views at 1024², all views per iteration
// and batches of 8; a whole 400-iteration fit with every view; each image term alone and both
// in one pass; the chamfer term; the rest of an iteration's work; and the Adam update against
// the plain loop it replaced. The views are rendered from the straight demo hairstyle
// (render_fit_views) and the strands are the generic groom, as a fit starts. The CPU time of the
// whole process per iteration is reported as a counter: on a machine shared with other work,
// wall time overstates the cost and cpu_ms / 2 is what two free cores take.
#include <benchmark/benchmark.h>
#include <tbb/parallel_for.h>

#include "bench/cpu_time.hpp"
#include "core/fit/adam.hpp"
#include "core/fit/fit_init.hpp"
#include "core/fit/fit_solver.hpp"
#include "core/fit/fit_synthetic.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

namespace ss::fit {
namespace {

using bench::timed;

struct Setup {
  SyntheticFitScene scene;
  FitProblem problem;
  StrandParam initial;
  Points points;
  Setup() {
    SyntheticFitSceneOptions o;
    o.strands = 10000;
    o.views = 32;
    o.size = 1024;
    o.head_resolution = 48;
    scene = make_synthetic_fit_scene(o);
    problem = build_fit_problem(scene.views, scene.head);
    InitOptions io;
    io.strands = 10000;
    initial = init_groom(scene.head, io);
    param_points(initial, &points);
  }
};

const Setup& setup() {
  static const Setup s;
  return s;
}

// The strands a fit has after 100 iterations (batches of 8 views) from the generic groom: most
// points inside the hair masks, where the orientation term does most of the work.
const StrandParam& fitted() {
  static const StrandParam param = [] {
    FitOptions o;
    o.iterations = 100;
    o.views_per_iteration = 8;
    o.snapshot_every = 0;
    return run_fit(setup().problem, setup().initial, o).param;
  }();
  return param;
}

// One Adam iteration; range(0) = views per iteration (0 = all 32), range(1) = 0 from the
// generic groom (where a fit starts), 1 from the strands after 100 iterations.
void BM_FitIteration(benchmark::State& state) {
  const Setup& s = setup();
  FitOptions o;
  o.iterations = 1;
  o.views_per_iteration = static_cast<int>(state.range(0));
  o.snapshot_every = 0;
  const std::vector<double> rest(s.initial.strand_count(), mean_segment_length(s.initial));
  StrandParam param = state.range(1) ? fitted() : s.initial;
  Points grad(param.offsets.rows(), 3);
  const std::size_t n = static_cast<std::size_t>(grad.size());
  std::vector<double> m(n, 0.0), v(n, 0.0);
  int it = 0;
  timed(state, [&] {
    const std::vector<int> views =
        iteration_views(s.problem.views.size(), o.views_per_iteration, it++);
    const FitTerms t = evaluate_fit(s.problem, param, rest, o, &grad, views);
    benchmark::DoNotOptimize(t.total);
    AdamStep a;
    a.step = 1e-6;  // small: the state stays where it was measured
    a.bias1 = 1 - std::pow(a.beta1, it);
    a.bias2 = 1 - std::pow(a.beta2, it);
    adam_update(a, grad.data(), m.data(), v.data(), param.offsets.data(), n);
  });
  state.counters["strands"] = static_cast<double>(s.initial.strand_count());
  state.counters["views"] = o.views_per_iteration > 0 ? o.views_per_iteration
                                                      : static_cast<double>(s.problem.views.size());
}

// A whole fit as `strand-studio fit` runs it with every view in every iteration: 400
// iterations from the generic groom, the time per iteration averaged over the fit (the report's
// seconds per iteration), with the first ten and the rest as counters.
void BM_WholeFit(benchmark::State& state) {
  const Setup& s = setup();
  FitOptions o;
  o.iterations = 400;
  o.views_per_iteration = 0;
  o.snapshot_every = 0;
  for (auto _ : state) {
    const FitResult r = run_fit(s.problem, s.initial, o);
    const std::vector<double>& t = r.seconds;
    const auto mean = [&](std::size_t a, std::size_t b) {
      double sum = 0;
      for (std::size_t i = a; i < b; ++i) sum += t[i];
      return sum / static_cast<double>(b - a);
    };
    state.SetIterationTime(mean(0, t.size()));
    state.counters["first10_s"] = mean(0, 10);
    state.counters["after50_s"] = mean(50, t.size());
    state.counters["slowest_s"] = *std::max_element(t.begin(), t.end());
  }
}

// The points of range(0) as BM_FitIteration's range(1).
Points state_points(const benchmark::State& state) {
  Points points = setup().points;
  if (state.range(0)) param_points(fitted(), &points);
  return points;
}

void BM_OrientationTerm(benchmark::State& state) {
  const Setup& s = setup();
  const Points points = state_points(state);
  Points g = Points::Zero(points.rows(), 3);
  timed(state,
        [&] { benchmark::DoNotOptimize(orientation_term(s.problem, points, 100, {}, 1, &g)); });
}

void BM_MaskTerm(benchmark::State& state) {
  const Setup& s = setup();
  const Points points = state_points(state);
  Points g = Points::Zero(points.rows(), 3);
  timed(state,
        [&] { benchmark::DoNotOptimize(mask_term(s.problem, points, 100, 0.01, {}, 1, &g)); });
}

void BM_ChamferTerm(benchmark::State& state) {
  const Setup& s = setup();
  const Points points = state_points(state);
  Points g = Points::Zero(points.rows(), 3);
  timed(state,
        [&] { benchmark::DoNotOptimize(chamfer_term(s.problem, points, 100, 0.01, 1, &g)); });
}

// Both image terms in the one pass evaluate_fit makes (orientation and mask with gradients).
void BM_ImageTerms(benchmark::State& state) {
  const Setup& s = setup();
  const Points points = state_points(state);
  Points g = Points::Zero(points.rows(), 3);
  timed(state, [&] {
    benchmark::DoNotOptimize(image_terms(s.problem, points, 100, 0.01, {}, {}, &g).mask);
  });
}

// What an iteration does besides the image and chamfer terms: the points from the offsets, the
// volume term, the chain to the offsets, length and curvature.
void BM_OtherTerms(benchmark::State& state) {
  const Setup& s = setup();
  const std::vector<double> rest(s.initial.strand_count(), mean_segment_length(s.initial));
  Points points, g = Points::Zero(s.points.rows(), 3), og;
  timed(state, [&] {
    param_points(s.initial, &points);
    benchmark::DoNotOptimize(volume_term(s.problem, points, 100, 0.01, 1, &g));
    param_offset_gradient(s.initial, g, &og);
    benchmark::DoNotOptimize(length_term(s.initial, rest, 1, &og));
    benchmark::DoNotOptimize(curvature_term(s.initial, rest, 1, &og));
  });
}

// The Adam update of 10k strands x 99 offsets: range(0) = 0 for the plain loop run_fit had
// (scalar square roots and divisions, one task per strand), 1 for adam_update.
void BM_AdamUpdate(benchmark::State& state) {
  const std::size_t n = 10000 * 99 * 3;
  std::vector<double> g(n), m(n, 0.0), v(n, 0.0), x(n, 0.0);
  for (std::size_t e = 0; e < n; ++e) g[e] = std::sin(0.001 * static_cast<double>(e));
  AdamStep a;
  a.bias1 = 1 - a.beta1;
  a.bias2 = 1 - a.beta2;
  timed(state, [&] {
    if (state.range(0)) {
      adam_update(a, g.data(), m.data(), v.data(), x.data(), n);
      return;
    }
    tbb::parallel_for(std::size_t(0), n / 297, [&](std::size_t s) {
      for (std::size_t e = s * 297; e < (s + 1) * 297; ++e) {
        const double ge = a.gradient_scale * g[e];
        m[e] = a.beta1 * m[e] + (1 - a.beta1) * ge;
        v[e] = a.beta2 * v[e] + (1 - a.beta2) * ge * ge;
        x[e] -= a.step * (m[e] / a.bias1) / (std::sqrt(v[e] / a.bias2) + a.epsilon);
      }
    });
  });
  benchmark::DoNotOptimize(x.data());
}

// Cancel latency: a fit over all 32 views per iteration is cancelled at a point that varies
// with the repetition (inside an iteration); the time from raising the flag to run_fit's return.
void BM_FitCancelLatency(benchmark::State& state) {
  const Setup& s = setup();
  FitOptions o;
  o.iterations = 1000;
  o.snapshot_every = 0;
  double worst = 0;
  int repetition = 0;
  for (auto _ : state) {
    std::atomic<bool> cancel{false};
    o.cancel = &cancel;
    std::chrono::steady_clock::time_point returned;
    std::thread fit([&] {
      benchmark::DoNotOptimize(run_fit(s.problem, s.initial, o).cancelled);
      returned = std::chrono::steady_clock::now();
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(600 + 137 * (repetition++ % 5)));
    const auto raised = std::chrono::steady_clock::now();
    cancel = true;
    fit.join();
    const double ms = std::chrono::duration<double, std::milli>(returned - raised).count();
    worst = std::max(worst, ms);
    state.SetIterationTime(ms / 1e3);
  }
  state.counters["worst_ms"] = worst;
}

BENCHMARK(BM_FitCancelLatency)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(10);
// Warmed up: a fit runs many iterations, and the first one also faults in the buffers the
// evaluation keeps between calls.
BENCHMARK(BM_FitIteration)
    ->Args({0, 0})
    ->Args({8, 0})
    ->Args({0, 1})
    ->Args({8, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinWarmUpTime(1.0);
BENCHMARK(BM_WholeFit)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(1);
BENCHMARK(BM_OrientationTerm)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MaskTerm)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ChamferTerm)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ImageTerms)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OtherTerms)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_AdamUpdate)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace ss::fit

BENCHMARK_MAIN();
