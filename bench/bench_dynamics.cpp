// Hair dynamics per frame as `strand-studio simulate --demo STYLE --track TRACK` runs it by
// default: the same demo source (10,000 x 100 strands, the analytic demo bust as collider), the
// same motion preset, the same options object (dynamics::SimulateJobOptions{}: 1000 guides, 2
// substeps, strands colliding with the body) and the same job (run_simulate_job, which measures
// every frame between steps, so caches are as cold as in the command), on 2 threads. The writing
// of frames is left out, as the command's ms per frame leaves it out. Counters are milliseconds
// per frame (wall time per stage: root transform, guide sim, collisions, follow interpolation,
// and their total, which is the manual time), the worst penetration over all strands and frames
// (mm) and the largest relative segment length error. BM_SimulateDefault's args: style (0 wavy,
// 1 curly), track (0 shake, 1 nod, 2 turn, 3 walk). BM_GuideCollisionsOnly is
// `--guide-collisions-only`, for reference (followers then sink into the head).
#include <benchmark/benchmark.h>

#include "core/anim/motion_presets.hpp"
#include "core/dynamics/simulate_job.hpp"
#include "core/synthetic/hairstyle.hpp"

#include <tbb/global_control.h>

#include <map>
#include <utility>

namespace ss {
namespace {

constexpr std::size_t kFrames = 240;  // as the documented commands: --frames 240

const dynamics::AnimationSource& source(synthetic::HairPreset preset) {
  static std::map<synthetic::HairPreset, dynamics::AnimationSource> cache;
  auto it = cache.find(preset);
  if (it == cache.end()) it = cache.emplace(preset, dynamics::demo_animation_source(preset)).first;
  return it->second;
}

// The track `simulate --track NAME --frames N` builds.
PoseTrackData track(anim::MotionPreset preset, std::size_t frames) {
  anim::MotionPresetParams p = anim::motion_preset_params(preset);
  p.frames = frames;
  return anim::make_motion_track(p);
}

void run(benchmark::State& state, synthetic::HairPreset style, anim::MotionPreset motion,
         dynamics::SimulateJobOptions options) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const dynamics::AnimationSource& src = source(style);
  const PoseTrackData t = track(motion, kFrames);
  options.frames = kFrames;
  dynamics::StageTimes sum;
  dynamics::FrameMeasures worst;
  for (auto _ : state) {
    const dynamics::SimulateJobResult r = dynamics::run_simulate_job(src, t, options);
    state.SetIterationTime(1e-3 * r.mean_times.total_ms());
    sum += r.mean_times;
    worst.merge(r.measures);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["root_transform_ms"] = sum.root_transform_ms / n;
  state.counters["guide_sim_ms"] = sum.guide_sim_ms / n;
  state.counters["collisions_ms"] = sum.collisions_ms / n;
  state.counters["follow_ms"] = sum.follow_ms / n;
  state.counters["total_ms"] = sum.total_ms() / n;
  state.counters["len_err"] = worst.max_segment_length_error;
  state.counters["pen_mm"] = 1e3 * worst.max_penetration_m;
}

const synthetic::HairPreset kStyles[] = {synthetic::HairPreset::Wavy, synthetic::HairPreset::Curly};
const anim::MotionPreset kTracks[] = {anim::MotionPreset::Shake, anim::MotionPreset::Nod,
                                      anim::MotionPreset::Turn, anim::MotionPreset::Walk};

void BM_SimulateDefault(benchmark::State& state) {
  run(state, kStyles[state.range(0)], kTracks[state.range(1)], dynamics::SimulateJobOptions{});
}
BENCHMARK(BM_SimulateDefault)
    ->ArgsProduct({{0, 1}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(1);

void BM_GuideCollisionsOnly(benchmark::State& state) {
  dynamics::SimulateJobOptions o;
  o.animation.follow.collide = false;
  run(state, kStyles[state.range(0)], anim::MotionPreset::Shake, o);
}
BENCHMARK(BM_GuideCollisionsOnly)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(1);

}  // namespace
}  // namespace ss

BENCHMARK_MAIN();
