// Scan figures: the default simulated capture (8 views x 100 frames of 176 x 144, straight
// hair) from frames in memory to the final mesh, with the time of every stage, ε before and
// after refinement and the distances to the true surface of the scan and of the naive baseline
// (average meshes + rigid registration + Poisson). The Poisson helper is found as the studio
// finds it (poisson_helper_path: one folder up from bench/, or STRAND_STUDIO_POISSON).
#include <benchmark/benchmark.h>

#include "app/resources.hpp"
#include "core/scan/multiview_registration.hpp"
#include "core/scan/scan_pipeline.hpp"
#include "core/scan/temporal_average.hpp"
#include "core/scan/tof_simulator.hpp"

namespace ss::scan {
namespace {

const TofCapture& capture() {
  static const TofCapture c = simulate_tof_capture(TofSimOptions{});
  return c;
}

// range(0): 1 also reconstructs the baseline and measures both against the truth.
void BM_ScanToFinalMesh(benchmark::State& state) {
  ScanOptions o;
  o.poisson_helper = poisson_helper_path();
  o.baseline = state.range(0) != 0;
  const TofCapture& c = capture();
  TofCapture without_truth;
  without_truth.views = c.views;
  ScanReport last;
  for (auto _ : state) {
    const ScanResult r = run_scan(o.baseline ? c : without_truth, o);
    last = r.report;
    state.SetIterationTime(r.report.seconds_total);
  }
  for (const auto& [stage, seconds] : last.seconds_per_stage)
    state.counters[stage + "_s"] = seconds;
  state.counters["eps_before_cm"] = last.eps_before_cm;
  state.counters["eps_after_cm"] = last.eps_after_cm;
  state.counters["iterations"] = static_cast<double>(last.eps_per_iteration_cm.size());
  if (last.gt_mean_cm) {
    state.counters["gt_mean_cm"] = *last.gt_mean_cm;
    state.counters["gt_p95_cm"] = *last.gt_p95_cm;
    state.counters["gt_hair_mean_cm"] = *last.gt_hair_mean_cm;
    state.counters["naive_gt_hair_mean_cm"] = last.naive_gt_hair_mean_cm.value_or(0);
    state.counters["naive_gt_mean_cm"] = last.naive_gt_mean_cm.value_or(0);
  }
}

// The floor of ε: the views of a capture without noise, bias, sway or deformation, placed by
// their true poses, so that every view samples the same surface exactly. What remains is the
// distance between closest vertices of two samplings of one surface on different pixel grids.
void BM_EpsilonOfExactViews(benchmark::State& state) {
  TofSimOptions o;
  o.frames = 2;
  o.depth_noise = 0;
  o.body_bias_max = 0;
  o.hair_bias_min = o.hair_bias_max = 0;
  o.hair_temporal_noise = 0;
  o.amplitude_noise = 0;
  o.jitter_translation = o.jitter_rotation = 0;
  o.deformation = 0;
  const TofCapture c = simulate_tof_capture(o);
  std::vector<ViewMesh> meshes;
  for (const TofView& v : c.views) meshes.push_back(average_view_mesh(v));
  std::vector<Eigen::Isometry3d> poses;
  for (const Eigen::Isometry3d& w : c.truth->world_to_camera)
    poses.push_back(c.truth->world_to_camera.front() * w.inverse());
  double eps = 0;
  for (auto _ : state) eps = correspondence_epsilon(meshes, poses);
  state.counters["eps_cm"] = 100 * eps;
}

BENCHMARK(BM_EpsilonOfExactViews)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_ScanToFinalMesh)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kSecond)
    ->UseManualTime()
    ->Iterations(3);

}  // namespace
}  // namespace ss::scan

BENCHMARK_MAIN();
