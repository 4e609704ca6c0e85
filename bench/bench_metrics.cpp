// Strand precision / recall / F-score figures: the full three-threshold table (both directions,
// ground truth resampled to 100 points) on
// - a friendly pair: two wavy hairstyles of 50k x 100 strands that agree to F ~ 99;
// - imperfect pairs (the workload of scoring a fit in progress): 50k x 100 strands grown on a
//   scalp cap against the same strands resampled to 80 points, 1.5 mm of noise and a fifth of
//   them offset by 5 mm (F(3/30) ~ 67), and the same at 100k x 100 against 100k x 100;
// - the uniform-grid reference on 5k-strand subsets of both (every 10th strand, so the density
//   drops tenfold), its cost extrapolated to 50k strands (x100: ten times the queries, each
//   seeing ten times the neighbours).
// `bench_metrics --write-pair DIR [--strands N] [--pred-points M]` writes the imperfect pair as
// DIR/gt.hair and DIR/pred.hair instead, for timing `strand-studio metrics` on files.
#include <benchmark/benchmark.h>

#include "core/io/strand_file.hpp"
#include "core/metrics/scalp_cap_pair.hpp"
#include "core/metrics/strand_metrics.hpp"
#include "core/synthetic/hairstyle.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
#include <string>

namespace ss {
namespace {

struct Pair {
  StrandSetData pred, gt;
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

Pair friendly_pair() {
  Pair r;
  const MeshData head = synthetic::make_head_bust();
  synthetic::HairParams params = synthetic::hair_params(synthetic::HairPreset::Wavy);
  params.strands = 50000;
  params.points_per_strand = 100;
  params.seed = 1;
  r.gt = synthetic::grow_hairstyle(head, params);
  params.seed = 2;
  r.pred = synthetic::grow_hairstyle(head, params);
  return r;
}

Pair imperfect_pair(std::size_t strands, std::uint32_t pred_points) {
  ScalpCapParams cap;
  cap.strands = strands;
  PerturbParams perturb;
  perturb.points_per_strand = pred_points;
  Pair r;
  r.gt = grow_scalp_cap(cap);
  r.pred = perturb_strands(r.gt, perturb);
  return r;
}

Pair subset(const Pair& p) {
  return {every_tenth(p.pred), every_tenth(p.gt)};
}

// Pairs are built once, on first use, so that --benchmark_filter runs only what it needs.
const Pair& pair(const std::string& name) {
  static std::map<std::string, Pair> pairs;
  auto it = pairs.find(name);
  if (it != pairs.end()) return it->second;
  Pair p = name == "friendly"       ? friendly_pair()
           : name == "friendly_5k"  ? subset(pair("friendly"))
           : name == "imperfect"    ? imperfect_pair(50000, 80)
           : name == "imperfect_5k" ? subset(pair("imperfect"))
                                    : imperfect_pair(100000, 100);
  return pairs.emplace(name, std::move(p)).first->second;
}

std::map<std::string, double> g_fast_s;  // mean wall time of strand_prf per pair

// CPU time of the whole process (all threads), seconds: the work done, whatever else is running.
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void report(benchmark::State& state, const std::vector<PrfScore>& scores) {
  state.counters["P_2/20"] = 100.0 * scores[0].precision;
  state.counters["R_2/20"] = 100.0 * scores[0].recall;
  state.counters["F_3/30"] = 100.0 * scores[1].f;
  state.counters["F_4/40"] = 100.0 * scores[2].f;
}

void run_fast(benchmark::State& state, const std::string& name) {
  const Pair& p = pair(name);
  std::vector<PrfScore> scores;
  double total = 0.0, cpu = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = process_cpu_s();
    scores = strand_prf(p.pred, p.gt);
    cpu += process_cpu_s() - c0;
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  g_fast_s[name] = total / static_cast<double>(state.iterations());
  state.counters["core_s"] = cpu / static_cast<double>(state.iterations());
  report(state, scores);
}

// The reference on a 5k subset, extrapolated to the 50k pair `full`.
void run_bruteforce(benchmark::State& state, const std::string& name, const std::string& full) {
  const Pair& p = pair(name);
  std::vector<PrfScore> scores;
  double total = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    scores = strand_prf_bruteforce(p.pred, p.gt);
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double per_run = total / static_cast<double>(state.iterations());
  state.counters["extrapolated_50k_s"] = per_run * 100.0;
  if (g_fast_s.count(full)) state.counters["ratio_vs_fast_50k"] = per_run * 100.0 / g_fast_s[full];
  report(state, scores);
}

void BM_StrandPrf50k(benchmark::State& state) {
  run_fast(state, "friendly");
}
BENCHMARK(BM_StrandPrf50k)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_StrandPrfImperfect50k(benchmark::State& state) {
  run_fast(state, "imperfect");
}
BENCHMARK(BM_StrandPrfImperfect50k)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_StrandPrfImperfect100k(benchmark::State& state) {
  run_fast(state, "imperfect_100k");
}
BENCHMARK(BM_StrandPrfImperfect100k)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_StrandPrf5k(benchmark::State& state) {
  run_fast(state, "friendly_5k");
}
BENCHMARK(BM_StrandPrf5k)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_StrandPrfImperfect5k(benchmark::State& state) {
  run_fast(state, "imperfect_5k");
}
BENCHMARK(BM_StrandPrfImperfect5k)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_StrandPrfBruteforce5k(benchmark::State& state) {
  run_bruteforce(state, "friendly_5k", "friendly");
}
BENCHMARK(BM_StrandPrfBruteforce5k)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_StrandPrfBruteforceImperfect5k(benchmark::State& state) {
  run_bruteforce(state, "imperfect_5k", "imperfect");
}
BENCHMARK(BM_StrandPrfBruteforceImperfect5k)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

// --write-pair DIR [--strands N] [--pred-points M]: writes the imperfect pair and returns true.
bool write_pair(int argc, char** argv) {
  std::string dir;
  std::size_t strands = 50000;
  std::uint32_t pred_points = 80;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--write-pair"))
      dir = argv[i + 1];
    else if (!std::strcmp(argv[i], "--strands"))
      strands = std::stoul(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--pred-points"))
      pred_points = std::stoul(argv[i + 1]);
  }
  if (dir.empty()) return false;
  const Pair p = imperfect_pair(strands, pred_points);
  std::filesystem::create_directories(dir);
  write_strands(std::filesystem::path(dir) / "gt.hair", p.gt);
  write_strands(std::filesystem::path(dir) / "pred.hair", p.pred);
  std::printf("wrote %s/gt.hair (%zu x %u) and %s/pred.hair (%zu x %u)\n", dir.c_str(),
              p.gt.strand_count(), p.gt.strand_size(0), dir.c_str(), p.pred.strand_count(),
              p.pred.strand_size(0));
  return true;
}

}  // namespace
}  // namespace ss

int main(int argc, char** argv) {
  if (ss::write_pair(argc, argv)) return 0;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
