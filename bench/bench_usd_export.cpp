// USD text export figures: write_usda of 10,000 and 100,000 strands of 100 points (coloured,
// default widths, Blender preset so every point is transformed), and 30 animation frames of the
// 10k set through the streaming writer. Files go to $TMPDIR/ss_bench_usd; the counter MB is the
// layer's size, MB_per_s the write speed.
#include <benchmark/benchmark.h>

#include "bench/cpu_time.hpp"
#include "core/io/usd_export.hpp"

#include <cmath>

namespace ss {
namespace {

namespace fs = std::filesystem;

fs::path bench_dir() {
  const fs::path dir = fs::temp_directory_path() / "ss_bench_usd";
  fs::create_directories(dir);
  return dir;
}

// `count` strands of 100 points hanging from a 10 cm sphere, metres, with colours.
std::shared_ptr<StrandSetData> hair(std::size_t count) {
  auto s = std::make_shared<StrandSetData>(StrandSetData::uniform(count, 100));
  s->colors = PointMatrix::Constant(s->positions.rows(), 3, 0.3f);
  for (std::size_t k = 0; k < count; ++k) {
    const float a = 2.399963f * static_cast<float>(k);
    const float h = 1.f - static_cast<float>(k) / static_cast<float>(count);
    const float r = std::sqrt(1.f - h * h);
    const Eigen::Vector3f root(0.1f * r * std::cos(a), 0.1f * h, 0.1f * r * std::sin(a));
    for (std::uint32_t i = 0; i < 100; ++i)
      s->positions.row(s->offsets[k] + i) = root + Eigen::Vector3f(0, -0.003f * i, 0.0001f * i);
  }
  return s;
}

void report_size(benchmark::State& state, const fs::path& path) {
  const double mb = static_cast<double>(fs::file_size(path)) / 1e6;
  state.counters["MB"] = mb;
  state.counters["MB_per_s"] =
      benchmark::Counter(mb * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_WriteUsda(benchmark::State& state) {
  Scene scene;
  scene.add("Hair",
            std::shared_ptr<const StrandSetData>(hair(static_cast<std::size_t>(state.range(0)))));
  SceneExportOptions options;
  options.preset = *find_export_preset("blender");
  const fs::path path = bench_dir() / "hair.usda";
  bench::timed(state, [&] { write_usda(path, scene, options); });
  report_size(state, path);
}
BENCHMARK(BM_WriteUsda)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

// Frames of the 10k set streamed into one layer, as a bake writes them.
void BM_StreamUsdaFrames(benchmark::State& state) {
  Scene scene;
  const auto strands = hair(10000);
  AnimationFileLayout layout;
  layout.frames = 30;
  layout.strands = strands;
  const fs::path path = bench_dir() / "frames.usda";
  bench::timed(state, [&] {
    auto writer = open_usda_animation(path, scene, {}, layout);
    for (std::size_t f = 0; f < layout.frames; ++f) writer->write_frame({}, *strands);
    writer->finish();
  });
  report_size(state, path);
}
BENCHMARK(BM_StreamUsdaFrames)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();

}  // namespace
}  // namespace ss

BENCHMARK_MAIN();
