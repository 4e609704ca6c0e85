// Rendering figures on this machine's renderer (llvmpipe here): snapshot time including context
// creation, and viewport frame times for the 10k x 100 demo as lines and ribbons, at full density
// and at the level of detail used while the camera moves.
#include <benchmark/benchmark.h>

#include "app/headless.hpp"
#include "app/resources.hpp"
#include "core/synthetic/demo_scene.hpp"
#include "render/engine.hpp"
#include "render/offscreen/offscreen_context.hpp"
#include "render/scene_bounds.hpp"
#include "render/strand_geometry.hpp"

namespace ss {
namespace {

void BM_SnapshotDemo1280x720(benchmark::State& state) {
  for (auto _ : state) {
    SnapshotRequest request;
    request.demo = "wavy";
    request.workspace = Workspace::Groom;
    request.width = 1280;
    request.height = 720;
    SnapshotTimings t;
    benchmark::DoNotOptimize(render_snapshot(request, &t));
    state.counters["context_ms"] = t.context_ms;
    state.counters["scene_ms"] = t.scene_ms;
    state.counters["render_ms"] = t.render_ms;
  }
}
BENCHMARK(BM_SnapshotDemo1280x720)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_DemoSceneBuild(benchmark::State& state) {
  for (auto _ : state) {
    Scene scene;
    benchmark::DoNotOptimize(synthetic::build_demo_scene(scene, synthetic::HairPreset::Wavy, 1));
  }
}
BENCHMARK(BM_DemoSceneBuild)->Unit(benchmark::kMillisecond)->Iterations(5);

// One viewport frame: the camera moved, so the whole picture is drawn again (GPU data cached).
void BM_ViewportFrame(benchmark::State& state) {
  const auto style = static_cast<StrandStyle>(state.range(0));
  const float fraction = static_cast<float>(state.range(1)) / 100.f;
  auto context = create_offscreen_context(64, 64);
  auto engine = create_gl_engine(resource_dir() / "shaders");
  Scene scene;
  synthetic::build_demo_scene(scene, synthetic::HairPreset::Wavy, 1);
  OrbitCamera orbit;
  orbit.frame(scene_bounds(scene, true));
  ViewSettings settings;
  settings.show_cameras = false;
  settings.strand_style = style;
  settings.strand_fraction = fraction;
  engine->render(scene, orbit.view(1280, 720), settings);  // uploads
  engine->wait_idle();
  for (auto _ : state) {
    orbit.orbit(3.f, 0.f);
    engine->render(scene, orbit.view(1280, 720), settings);
    engine->wait_idle();
  }
  state.counters["segments"] = static_cast<double>(engine->stats().segments_drawn);
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ViewportFrame)
    ->ArgNames({"style", "percent"})
    ->Args({static_cast<int>(StrandStyle::Lines), 100})
    ->Args({static_cast<int>(StrandStyle::Ribbons), 100})
    ->Args({static_cast<int>(StrandStyle::Lines), 10})
    ->Args({static_cast<int>(StrandStyle::Ribbons), 10})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();

// The first frame after loading a scene: vertex data built and uploaded, then drawn.
void BM_UploadAndFirstFrame(benchmark::State& state) {
  auto context = create_offscreen_context(64, 64);
  Scene scene;
  synthetic::build_demo_scene(scene, synthetic::HairPreset::Wavy, 1);
  OrbitCamera orbit;
  orbit.frame(scene_bounds(scene, true));
  for (auto _ : state) {
    auto engine = create_gl_engine(resource_dir() / "shaders");
    engine->render(scene, orbit.view(1280, 720), ViewSettings{});
    engine->wait_idle();
  }
}
BENCHMARK(BM_UploadAndFirstFrame)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace
}  // namespace ss

BENCHMARK_MAIN();
