// Groom figures on the wavy demo (bust + 10k x 100 hairstyle, its 48 guides): regenerating
// 10k and 100k fibres of 100 points after a guide edit (reused roots and binding; blending and
// containment in the hair volume included), the root sampling and binding that an edit does
// not repeat, and building the hair volume. Fibres-inside fractions are reported as counters,
// and so is the CPU time of the whole process per iteration (all threads): on a machine shared
// with other work, wall time overstates the cost and cpu_ms / 2 is what two free cores take
// for the parallel parts.
#include <benchmark/benchmark.h>

#include "bench/cpu_time.hpp"
#include "core/geom/hair_volume.hpp"
#include "core/groom/groom.hpp"
#include "core/synthetic/demo_scene.hpp"

#include <memory>

namespace ss {
namespace {

using bench::timed;

struct Demo {
  Scene scene;
  synthetic::DemoNodes nodes;
  std::shared_ptr<const MeshData> head;
  std::shared_ptr<const StrandSetData> hair;
  std::shared_ptr<const GuideSetData> guides;
  geom::HairVolume volume;
  Demo() {
    nodes = synthetic::build_demo_scene(scene, synthetic::HairPreset::Wavy);
    head = scene.find(nodes.head)->as<MeshData>();
    hair = scene.find(nodes.hair)->as<StrandSetData>();
    guides = scene.find(nodes.guides)->as<GuideSetData>();
    volume = geom::build_hair_volume(*head, *hair);
  }
};

const Demo& demo() {
  static const Demo d;
  return d;
}

// A guide edit: every guide's tip half swept sideways by `amount` metres.
GuideSetData edited(const GuideSetData& in, float amount) {
  GuideSetData g = in;
  for (std::size_t s = 0; s < g.curves.strand_count(); ++s) {
    const std::uint32_t a = g.curves.offsets[s], b = g.curves.offsets[s + 1];
    for (std::uint32_t i = (a + b) / 2; i < b; ++i) g.curves.positions(i, 0) += amount;
  }
  return g;
}

void regenerate(benchmark::State& state) {
  const Demo& d = demo();
  groom::GroomDescription desc;
  desc.fibre_count = static_cast<std::size_t>(state.range(0));
  groom::FibreGenerator gen;
  gen.generate(d.head, *d.guides, desc, &d.volume);  // roots and binding, once
  const GuideSetData a = edited(*d.guides, 0.002f), b = edited(*d.guides, -0.002f);
  StrandSetData fibres;
  int n = 0;
  timed(state, [&] {
    fibres = gen.generate(d.head, (n++ & 1) ? a : b, desc, &d.volume);
    benchmark::DoNotOptimize(fibres.positions.data());
  });
  if (!gen.last_reuse().roots || !gen.last_reuse().binding) state.SkipWithError("no reuse");
  state.counters["inside_%"] = 100.0 * geom::hair_volume_inside_fraction(d.volume, fibres);
  state.counters["points"] = static_cast<double>(fibres.point_count());
}
BENCHMARK(regenerate)
    ->Name("BM_Regenerate/fibres")
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void regenerate_uncontained(benchmark::State& state) {
  const Demo& d = demo();
  groom::GroomDescription desc;
  desc.fibre_count = static_cast<std::size_t>(state.range(0));
  groom::FibreGenerator gen;
  gen.generate(d.head, *d.guides, desc);
  const GuideSetData a = edited(*d.guides, 0.002f);
  StrandSetData fibres;
  timed(state, [&] {
    fibres = gen.generate(d.head, a, desc);
    benchmark::DoNotOptimize(fibres.positions.data());
  });
  state.counters["inside_%"] = 100.0 * geom::hair_volume_inside_fraction(d.volume, fibres);
}
BENCHMARK(regenerate_uncontained)
    ->Name("BM_RegenerateNoContainment/fibres")
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void root_sampling(benchmark::State& state) {
  const Demo& d = demo();
  timed(state, [&] {
    const groom::ScalpSamples roots =
        groom::sample_scalp(*d.head, static_cast<std::size_t>(state.range(0)));
    benchmark::DoNotOptimize(roots.positions.data());
  });
}
BENCHMARK(root_sampling)
    ->Name("BM_RootSampling/roots")
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void binding(benchmark::State& state) {
  const Demo& d = demo();
  groom::GroomDescription desc;
  desc.fibre_count = 100000;
  desc.binding.weighting = static_cast<groom::FibreWeighting>(state.range(0));
  groom::FibreGenerator gen;
  gen.generate(d.head, *d.guides, desc);
  const groom::GuideShapes shapes = groom::prepare_guides(
      d.guides->curves, groom::guide_root_normals(*d.guides, *d.head), gen.field(), 100);
  timed(state, [&] {
    const groom::FibreBinding b =
        groom::bind_fibres(gen.roots(), shapes.roots, gen.field(), desc.binding);
    benchmark::DoNotOptimize(b.weights.data());
  });
  state.SetLabel(groom::fibre_weighting_name(desc.binding.weighting));
}
BENCHMARK(binding)
    ->Name("BM_Bind100k/weighting")
    ->Arg(0)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void hair_volume(benchmark::State& state) {
  const Demo& d = demo();
  std::size_t vertices = 0;
  timed(state, [&] {
    const geom::HairVolume v = geom::build_hair_volume(*d.head, *d.hair);
    vertices = v.surface->mesh.n_vertices();
  });
  state.counters["vertices"] = static_cast<double>(vertices);
  state.counters["inside_%"] = 100.0 * geom::hair_volume_inside_fraction(d.volume, *d.hair);
}
BENCHMARK(hair_volume)
    ->Name("BM_HairVolumeBuild")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace
}  // namespace ss

BENCHMARK_MAIN();
