// Import figures: a 100,000 x 100 .hair file and a 500k-triangle mesh (binary PLY and OBJ) read,
// converted and added to the studio's scene as one undo step (Studio::import_now, the command
// behind File > Import, drops and --import), and the strands until drawn: the same import then
// the first viewport frame (vertex data built, uploaded and drawn at 64 x 64 on llvmpipe). The
// files are written once to $TMPDIR/ss_bench_import.
#include <benchmark/benchmark.h>

#include "app/resources.hpp"
#include "app/studio.hpp"
#include "bench/cpu_time.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/strand_file.hpp"
#include "render/offscreen/offscreen_context.hpp"
#include "render/scene_bounds.hpp"

#include <cmath>
#include <stdexcept>

namespace ss {
namespace {

namespace fs = std::filesystem;

// Renders nothing: the studio's core work alone.
class NullEngine final : public RenderEngine {
 public:
  void render(const Scene&, const ViewCamera&, const ViewSettings&) override {}
  std::uintptr_t color_texture() const override { return 0; }
  Image8 read_pixels() const override { return {}; }
  const FrameStats& stats() const override { return stats_; }
  void wait_idle() const override {}
  std::uintptr_t image_texture(const std::string&, const Image8&, std::uint64_t) override {
    return 0;
  }
  void collect_garbage(const Scene&) override {}

 private:
  FrameStats stats_;
};

fs::path bench_dir() {
  const fs::path dir = fs::temp_directory_path() / "ss_bench_import";
  fs::create_directories(dir);
  return dir;
}

// 100,000 strands of 100 points hanging from a 10 cm sphere, metres.
const fs::path& hair_file() {
  static const fs::path path = [] {
    const fs::path p = bench_dir() / "hair_100k_x_100.hair";
    if (fs::exists(p)) return p;
    StrandSetData s = StrandSetData::uniform(100000, 100);
    for (std::size_t k = 0; k < s.strand_count(); ++k) {
      const float a = 2.399963f * static_cast<float>(k), h = 1.f - static_cast<float>(k) / 1e5f;
      const float r = std::sqrt(1.f - h * h);
      const Eigen::Vector3f root(0.1f * r * std::cos(a), 0.1f * h, 0.1f * r * std::sin(a));
      for (std::uint32_t i = 0; i < 100; ++i)
        s.positions.row(s.offsets[k] + i) = root + Eigen::Vector3f(0, -0.003f * i, 0);
    }
    write_strands(p, s);
    return p;
  }();
  return path;
}

// A 501 x 501 height field: 251,001 vertices and 500,000 triangles, 30 cm across.
const fs::path& mesh_file(const std::string& extension) {
  static std::map<std::string, fs::path> files;
  fs::path& path = files[extension];
  if (!path.empty()) return path;
  path = bench_dir() / ("grid_500k" + extension);
  if (fs::exists(path)) return path;
  MeshData m;
  const int n = 501;
  std::vector<TriMesh::VertexHandle> v(static_cast<std::size_t>(n * n));
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      v[static_cast<std::size_t>(y * n + x)] = m.mesh.add_vertex(
          {0.3f * x / (n - 1), 0.02f * std::sin(0.05f * static_cast<float>(x * y)),
           0.3f * y / (n - 1)});
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      const auto at = [&](int dx, int dy) {
        return v[static_cast<std::size_t>((y + dy) * n + x + dx)];
      };
      m.mesh.add_face(at(0, 0), at(0, 1), at(1, 1));
      m.mesh.add_face(at(0, 0), at(1, 1), at(1, 0));
    }
  write_mesh_file(path, m);
  return path;
}

void import_into(Studio& studio, const fs::path& path) {
  std::string error;
  if (!studio.import_now(path, {}, 0, &error)) throw std::runtime_error(error);
}

// Each iteration imports into an empty scene; emptying it is not timed.
void run_imports(benchmark::State& state, Studio& studio, const fs::path& path,
                 const std::function<void()>& after = {}) {
  double cpu = 0;
  for (auto _ : state) {
    state.PauseTiming();
    studio.new_scene();
    state.ResumeTiming();
    const double c0 = bench::process_cpu_ms();
    import_into(studio, path);
    if (after) after();
    cpu += bench::process_cpu_ms() - c0;
  }
  state.counters["cpu_ms"] = cpu / static_cast<double>(state.iterations());
  state.counters["file_MB"] = static_cast<double>(fs::file_size(path)) / 1e6;
}

void BM_ImportHair100kx100(benchmark::State& state) {
  NullEngine engine;
  Studio studio(engine, {});
  run_imports(state, studio, hair_file());
}
BENCHMARK(BM_ImportHair100kx100)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

void BM_ImportHair100kx100UntilDrawn(benchmark::State& state) {
  auto context = create_offscreen_context(64, 64);
  auto engine = create_gl_engine(resource_dir() / "shaders");
  Studio studio(*engine, {});
  run_imports(state, studio, hair_file(), [&] {
    studio.render_viewport(64, 64);
    engine->wait_idle();
  });
}
BENCHMARK(BM_ImportHair100kx100UntilDrawn)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

void BM_ImportMesh500k(benchmark::State& state, const char* extension) {
  NullEngine engine;
  Studio studio(engine, {});
  run_imports(state, studio, mesh_file(extension));
}
BENCHMARK_CAPTURE(BM_ImportMesh500k, ply, ".ply")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ImportMesh500k, obj, ".obj")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

}  // namespace
}  // namespace ss

BENCHMARK_MAIN();
