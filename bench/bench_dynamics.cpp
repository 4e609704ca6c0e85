// Hair dynamics per frame, with a breakdown per stage: 1000 guides simulated (2 substeps,
// collisions with the analytic demo bust) driving the demo's 10,000 x 100 wavy strands under a
// shake, on 2 threads. Counters are milliseconds per frame: wall time per stage (root transform,
// guide sim, collisions, follow interpolation), their total, and the process CPU time of a frame
// (all threads). First arg 0: only the guides collide (the interpolated strands do not); 1: the
// strands are pushed out of the bust too. Second arg 1: between frames, 64 MB are written (as
// baking a frame to disk and measuring it do), so every frame starts with cold caches.
#include <benchmark/benchmark.h>

#include "bench/cpu_time.hpp"
#include "core/anim/motion_presets.hpp"
#include "core/dynamics/hair_animation.hpp"
#include "core/synthetic/hairstyle.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <tbb/global_control.h>

#include <memory>
#include <vector>

namespace ss {
namespace {

using bench::process_cpu_ms;

struct Setup {
  StrandSetData hair;
  std::shared_ptr<const dynamics::BodyCollider> collider;
  PoseTrackData track;
};

const Setup& setup() {
  static const Setup s = [] {
    Setup r;
    const MeshData head = synthetic::make_head_bust();
    r.hair = synthetic::grow_hairstyle(head, synthetic::hair_params(synthetic::HairPreset::Wavy));
    Eigen::Vector3f lo, hi;
    dynamics::strand_reach_box(r.hair, &lo, &hi);
    r.collider = std::make_shared<dynamics::BodyCollider>(
        dynamics::collider_from_shape(synthetic::HeadShape(), lo, hi));
    anim::MotionPresetParams p = anim::motion_preset_params(anim::MotionPreset::Shake);
    p.frames = 600;
    r.track = anim::make_motion_track(p);
    return r;
  }();
  return s;
}

void BM_HairDynamicsFrame(benchmark::State& state) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const Setup& s = setup();
  dynamics::HairAnimationOptions o;
  o.guide_count = 1000;
  o.follow.collide = state.range(0) != 0;
  dynamics::HairAnimation anim(s.hair, s.collider, o);
  const double dt = 1.0 / s.track.frames_per_second;
  anim.reset(anim::sample_pose(s.track, 0), dt);
  std::size_t frame = 1;
  // Warm up: the hair is swinging when the timing starts.
  for (; frame < 30; ++frame) anim.step(anim::sample_pose(s.track, static_cast<double>(frame)), dt);
  dynamics::StageTimes sum;
  double cpu = 0;
  std::vector<float> flush(state.range(1) != 0 ? 16u << 20 : 0);
  float salt = 0;
  for (auto _ : state) {
    if (!flush.empty()) {
      for (float& f : flush) f += salt;
      salt += 1.0f;
      benchmark::DoNotOptimize(flush.data());
    }
    const double c0 = process_cpu_ms();
    anim.step(anim::sample_pose(s.track, static_cast<double>(frame)), dt);
    cpu += process_cpu_ms() - c0;
    sum += anim.last_times();
    frame = frame + 1 < s.track.frame_count() ? frame + 1 : 1;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["root_transform_ms"] = sum.root_transform_ms / n;
  state.counters["guide_sim_ms"] = sum.guide_sim_ms / n;
  state.counters["collisions_ms"] = sum.collisions_ms / n;
  state.counters["follow_ms"] = sum.follow_ms / n;
  state.counters["total_ms"] = sum.total_ms() / n;
  state.counters["cpu_ms"] = cpu / n;
  const dynamics::FrameMeasures m = anim.measure();
  state.counters["len_err"] = m.max_segment_length_error;
  state.counters["pen_mm"] = 1e3 * m.max_penetration_m;
}
BENCHMARK(BM_HairDynamicsFrame)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(120);

}  // namespace
}  // namespace ss

BENCHMARK_MAIN();
