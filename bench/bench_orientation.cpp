// Orientation maps: the fast method at 512^2, 1024^2 and 2048^2 (photo in, grey and band-pass
// included) in milliseconds per megapixel, with the process's peak RSS after the 2048^2 runs;
// then the direct method (every kernel at every pixel, double) at 256^2 with the ratio of the
// two per megapixel, and the agreement of their outputs on that image. Then what `orient` does
// around the kernel: each stage of one photo alone (BM_OrientStages), the overlapped job with
// every output written (BM_OrientationJob) and the PNG encodings tried for the outputs
// (BM_PngEncoding). Files go to $TMPDIR/bench_orientation.
#include <benchmark/benchmark.h>

#include "core/io/orientation_map_file.hpp"
#include "core/io/png_image.hpp"
#include "core/orientation/band_pass.hpp"
#include "core/orientation/orientation_direct.hpp"
#include "core/orientation/orientation_job.hpp"
#include "core/orientation/orientation_map.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <numbers>
#include <random>

#include <time.h>

namespace ss {
namespace {

// Wavy strand-like stripes with noise and a per-region brightness change, like a hair photo.
RgbImage make_photo(int n) {
  std::mt19937 rng(static_cast<unsigned>(n));
  std::normal_distribution<double> noise(0.0, 8.0);
  RgbImage im{n, n, std::vector<float>(3 * static_cast<std::size_t>(n) * n)};
  const double s = 512.0 / n;  // the same picture at every size
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const double u = x * s, v = y * s;
      const double angle = 0.6 * std::sin(u / 90.0) + 0.4 * std::cos(v / 70.0);
      const double phase =
          2 * std::numbers::pi * 0.2 / s * (x * std::cos(angle) - y * std::sin(angle));
      const double value = 100 + 60 * std::sin(phase) + 30 * std::sin(u / 40.0) + noise(rng);
      float* p = &im.pixels[3 * (static_cast<std::size_t>(y) * n + x)];
      p[0] = static_cast<float>(std::clamp(value * 1.1, 0.0, 255.0));
      p[1] = static_cast<float>(std::clamp(value * 0.9, 0.0, 255.0));
      p[2] = static_cast<float>(std::clamp(value * 0.7, 0.0, 255.0));
    }
  return im;
}

const RgbImage& photo(int n) {
  static std::map<int, RgbImage> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, make_photo(n)).first;
  return it->second;
}

// CPU time of the whole process (all threads), seconds: the work done, whatever else is running.
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // kilobytes on Linux
}

double g_fast_ms_per_mp = 0.0;

void BM_OrientationFast(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const RgbImage& im = photo(n);
  double total = 0.0, cpu = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = process_cpu_s();
    const OrientationMap map = compute_orientation_map(im);
    cpu += process_cpu_s() - c0;
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(map.bins.data());
  }
  const double mp = static_cast<double>(n) * n / 1e6;
  const double ms_per_mp = 1e3 * total / static_cast<double>(state.iterations()) / mp;
  state.counters["ms_per_MP"] = ms_per_mp;
  state.counters["s_per_image"] = total / static_cast<double>(state.iterations());
  state.counters["cpu_s_per_image"] = cpu / static_cast<double>(state.iterations());
  if (n == 2048) {
    state.counters["peak_rss_MiB"] = peak_rss_mib();
    g_fast_ms_per_mp = ms_per_mp;
  }
}
BENCHMARK(BM_OrientationFast)
    ->Arg(512)
    ->Arg(1024)
    ->Arg(2048)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

void BM_OrientationDirect(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const RgbImage& im = photo(n);
  OrientationMap direct;
  double total = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    direct = orientation_map_direct(band_pass(grey_image(im)));
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double mp = static_cast<double>(n) * n / 1e6;
  const double ms_per_mp = 1e3 * total / static_cast<double>(state.iterations()) / mp;
  state.counters["ms_per_MP"] = ms_per_mp;
  if (g_fast_ms_per_mp > 0.0) state.counters["ratio_vs_fast_2048"] = ms_per_mp / g_fast_ms_per_mp;

  // The fast method on the same image: ratio, and agreement by the acceptance rule.
  const auto t0 = std::chrono::steady_clock::now();
  constexpr int kFastRuns = 5;
  OrientationMap fast;
  for (int i = 0; i < kFastRuns; ++i) fast = compute_orientation_map(im);
  const double fast_ms_per_mp =
      1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
      kFastRuns / mp;
  state.counters["ratio_vs_fast_same_image"] = ms_per_mp / fast_ms_per_mp;
  const FloatImage band = band_pass(grey_image(im));
  std::size_t same = 0, unexplained = 0;
  double worst_variance = 0.0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * n + x;
      double expected = direct.variance[i];
      if (fast.bins[i] == direct.bins[i]) {
        ++same;
      } else {
        auto f = orientation_responses(band, x, y);
        for (double& v : f) v = std::abs(v);
        auto sorted = f;
        std::partial_sort(sorted.begin(), sorted.begin() + 2, sorted.end(), std::greater<>());
        if (sorted[0] - sorted[1] > 1e-4 * sorted[0]) ++unexplained;
        expected = orientation_variance(f, fast.bins[i]);
      }
      worst_variance = std::max(worst_variance, std::abs(fast.variance[i] - expected) / expected);
    }
  state.counters["agree_pct"] = 100.0 * static_cast<double>(same) / (static_cast<double>(n) * n);
  state.counters["unexplained"] = static_cast<double>(unexplained);
  state.counters["max_var_rel_err"] = worst_variance;
}
BENCHMARK(BM_OrientationDirect)
    ->Arg(256)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

namespace fs = std::filesystem;

fs::path bench_dir() {
  const fs::path dir = fs::temp_directory_path() / "bench_orientation";
  fs::create_directories(dir);
  return dir;
}

double seconds_of(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Image8 photo_bytes(const RgbImage& im) {
  Image8 out{im.width, im.height, 3, std::vector<std::uint8_t>(im.pixels.size())};
  for (std::size_t i = 0; i < im.pixels.size(); ++i)
    out.pixels[i] = static_cast<std::uint8_t>(std::lround(im.pixels[i]));
  return out;
}

// Each stage of one photo on its own, one after the other, wall ms: what `orient` did per photo
// before its stages overlapped.
void BM_OrientStages(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const fs::path dir = bench_dir(), in = dir / "photo.png";
  write_png(in, photo_bytes(photo(n)));
  std::map<std::string, double> ms;
  for (auto _ : state) {
    RgbImage im;
    OrientationMap map;
    Image8 preview;
    ms["read"] += seconds_of([&] { im = read_rgb_image(in); });
    ms["map"] += seconds_of([&] { map = compute_orientation_map(im); });
    ms["write_bins"] += seconds_of([&] { write_orientation_png(dir / "o.png", map); });
    ms["write_variance"] += seconds_of([&] { write_variance_tiff(dir / "v.tiff", map); });
    ms["preview_image"] += seconds_of([&] { preview = orientation_preview(map); });
    ms["write_preview"] += seconds_of([&] { write_orientation_preview(dir / "p.png", map); });
  }
  for (const auto& [name, s] : ms)
    state.counters[name + "_ms"] = 1e3 * s / static_cast<double>(state.iterations());
  state.counters["preview_MB"] = static_cast<double>(fs::file_size(dir / "p.png")) / 1e6;
  state.counters["bins_MB"] = static_cast<double>(fs::file_size(dir / "o.png")) / 1e6;
}
BENCHMARK(BM_OrientStages)
    ->Arg(1024)
    ->Arg(2048)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// The orient pipeline as the command runs it (read ahead, written behind, every output, maps
// freed once written) on `count` photos of n^2 written as PNG files: wall seconds per batch and
// per photo, and process CPU seconds per photo. The command adds its start-up (about 0.1 s of
// dynamic linking) to these.
void BM_OrientationJob(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), count = static_cast<int>(state.range(1));
  const fs::path dir = bench_dir() / ("job" + std::to_string(n));
  fs::create_directories(dir / "out");
  std::vector<OrientationPhoto> photos(static_cast<std::size_t>(count));
  const Image8 bytes = photo_bytes(photo(n));
  for (int k = 0; k < count; ++k) {
    const std::string stem = "view_" + std::to_string(k);
    OrientationPhoto& p = photos[static_cast<std::size_t>(k)];
    p.image = dir / (stem + ".png");
    write_png(p.image, bytes);
    p.outputs = {dir / "out" / (stem + ".png"), dir / "out" / (stem + ".tiff"),
                 dir / "out" / (stem + "_preview.png")};
  }
  OrientationJobOptions options;
  options.keep_maps = false;
  double wall = 0.0, cpu = 0.0;
  for (auto _ : state) {
    const double c0 = process_cpu_s();
    wall += seconds_of([&] {
      for (const auto& r : run_orientation_job(photos, options))
        if (!r.error.empty()) state.SkipWithError(r.error.c_str());
    });
    cpu += process_cpu_s() - c0;
  }
  const double runs = static_cast<double>(state.iterations());
  state.counters["s_per_batch"] = wall / runs;
  state.counters["s_per_photo"] = wall / runs / count;
  state.counters["cpu_s_per_photo"] = cpu / runs / count;
}
BENCHMARK(BM_OrientationJob)
    ->Args({2048, 1})
    ->Args({1024, 32})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// PNG encodings of the two PNG outputs (bins, preview) of a 2048^2 map: wall ms and MB.
void BM_PngEncoding(benchmark::State& state) {
  using F = PngEncoding::Filter;
  static const std::vector<PngEncoding> kEncodings = {
      {6, F::Adaptive, false}, {1, F::Adaptive, false}, {1, F::None, false}, {1, F::Sub, false},
      {1, F::Up, false},       {1, F::Paeth, false},    {1, F::Sub, true},   {1, F::Up, true},
      {3, F::Sub, false},      {1, F::None, true},      {1, F::Up, true, 1}, {1, F::None, true, 1},
      {1, F::Up, true, 2},     {1, F::None, true, 2}};
  const PngEncoding e = kEncodings[static_cast<std::size_t>(state.range(0))];
  static const OrientationMap map = compute_orientation_map(photo(2048));
  static const Image8 preview = orientation_preview(map);
  const Image8 bins{map.width, map.height, 1, map.bins};
  const fs::path dir = bench_dir();
  double bins_s = 0, preview_s = 0;
  for (auto _ : state) {
    bins_s += seconds_of([&] { write_png(dir / "e_o.png", bins, e); });
    preview_s += seconds_of([&] { write_png(dir / "e_p.png", preview, e); });
  }
  const double k = 1e3 / static_cast<double>(state.iterations());
  state.counters["level"] = e.level;
  state.counters["filter"] = static_cast<double>(e.filter);
  state.counters["rle"] = e.rle;
  state.counters["threads"] = e.threads;
  state.counters["bins_ms"] = bins_s * k;
  state.counters["preview_ms"] = preview_s * k;
  state.counters["bins_MB"] = static_cast<double>(fs::file_size(dir / "e_o.png")) / 1e6;
  state.counters["preview_MB"] = static_cast<double>(fs::file_size(dir / "e_p.png")) / 1e6;
}
BENCHMARK(BM_PngEncoding)
    ->DenseRange(0, 13)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace
}  // namespace ss

BENCHMARK_MAIN();
