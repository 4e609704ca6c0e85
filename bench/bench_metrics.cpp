// Strand precision / recall / F-score figures: the full three-threshold table (both directions,
// ground truth resampled to 100 points) for 50k x 100 strands against 50k x 100, with the KD-tree
// path, and the uniform-grid reference on a 5k-strand subset (every 10th strand, so the density
// drops tenfold) with its cost extrapolated to 50k strands (x100: ten times the queries, each
// seeing ten times the neighbours).
#include <benchmark/benchmark.h>

#include "core/metrics/strand_metrics.hpp"
#include "core/synthetic/hairstyle.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <chrono>
#include <ctime>

namespace ss {
namespace {

struct Sets {
  StrandSetData pred, gt, pred_5k, gt_5k;
};

StrandSetData every_tenth(const StrandSetData& in) {
  StrandSetData out;
  out.offsets.push_back(0);
  std::vector<std::size_t> picked;
  for (std::size_t s = 0; s < in.strand_count(); s += 10) {
    picked.push_back(s);
    out.offsets.push_back(out.offsets.back() + in.strand_size(s));
  }
  out.positions.resize(out.offsets.back(), 3);
  for (std::size_t k = 0; k < picked.size(); ++k)
    out.positions.middleRows(out.offsets[k], out.strand_size(k)) =
        in.positions.middleRows(in.offsets[picked[k]], in.strand_size(picked[k]));
  return out;
}

const Sets& sets() {
  static const Sets s = [] {
    Sets r;
    const MeshData head = synthetic::make_head_bust();
    synthetic::HairParams params = synthetic::hair_params(synthetic::HairPreset::Wavy);
    params.strands = 50000;
    params.points_per_strand = 100;
    params.seed = 1;
    r.gt = synthetic::grow_hairstyle(head, params);
    params.seed = 2;
    r.pred = synthetic::grow_hairstyle(head, params);
    r.gt_5k = every_tenth(r.gt);
    r.pred_5k = every_tenth(r.pred);
    return r;
  }();
  return s;
}

double g_fast_50k_s = 0.0;

// CPU time of the whole process (all threads), seconds: the work done, whatever else is running.
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void report(benchmark::State& state, const std::vector<PrfScore>& scores) {
  state.counters["P_2/20"] = 100.0 * scores[0].precision;
  state.counters["R_2/20"] = 100.0 * scores[0].recall;
  state.counters["F_4/40"] = 100.0 * scores[2].f;
}

void BM_StrandPrf50k(benchmark::State& state) {
  const Sets& s = sets();
  std::vector<PrfScore> scores;
  double total = 0.0, cpu = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = process_cpu_s();
    scores = strand_prf(s.pred, s.gt);
    cpu += process_cpu_s() - c0;
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  g_fast_50k_s = total / static_cast<double>(state.iterations());
  state.counters["core_s"] = cpu / static_cast<double>(state.iterations());
  report(state, scores);
}
BENCHMARK(BM_StrandPrf50k)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_StrandPrf5k(benchmark::State& state) {
  const Sets& s = sets();
  std::vector<PrfScore> scores;
  for (auto _ : state) scores = strand_prf(s.pred_5k, s.gt_5k);
  report(state, scores);
}
BENCHMARK(BM_StrandPrf5k)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_StrandPrfBruteforce5k(benchmark::State& state) {
  const Sets& s = sets();
  std::vector<PrfScore> scores;
  double total = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    scores = strand_prf_bruteforce(s.pred_5k, s.gt_5k);
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double per_run = total / static_cast<double>(state.iterations());
  state.counters["extrapolated_50k_s"] = per_run * 100.0;
  if (g_fast_50k_s > 0.0) state.counters["ratio_vs_fast_50k"] = per_run * 100.0 / g_fast_50k_s;
  report(state, scores);
}
BENCHMARK(BM_StrandPrfBruteforce5k)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace ss

BENCHMARK_MAIN();
