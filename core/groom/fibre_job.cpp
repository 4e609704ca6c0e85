#include "core/groom/fibre_job.hpp"

#include "core/geom/surface_query.hpp"
#include "core/groom/scalp_sampling.hpp"
#include "core/synthetic/demo_scene.hpp"

#include <chrono>

namespace ss::groom {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

NodeId first_scalp_mesh(const Scene& scene) {
  for (NodeId id : scene.nodes_of_kind(NodeKind::Mesh))
    if (auto mesh = scene.find(id)->as<MeshData>();
        mesh && labelled_area(*mesh, RegionLabel::Scalp) > 0)
      return id;
  return 0;
}

std::shared_ptr<const GuideSetData> guides_for(const Scene& scene, NodeId mesh) {
  std::shared_ptr<const GuideSetData> any;
  for (NodeId id : scene.nodes_of_kind(NodeKind::GuideSet)) {
    auto g = scene.find(id)->as<GuideSetData>();
    if (!g || g->curves.strand_count() == 0) continue;
    if (g->mesh == mesh) return g;
    if (!any) any = g;
  }
  return any;
}

bool is_closed(const std::shared_ptr<const MeshData>& mesh) {
  const geom::SurfaceQuery query({geom::SurfaceMesh{mesh}});
  return query.is_closed(0);
}

// Grows the fibres, inside `volume` when it is not null.
void grow(const FibreSource& source, GroomDescription description, const geom::HairVolume* volume,
          FibreGenerator& generator, FibreJobResult& r) {
  description.fibres.contain = volume != nullptr;
  r.fibres = generator.generate(source.mesh, *source.guides, description, volume);
}

}  // namespace

FibreSource demo_fibre_source(synthetic::HairPreset preset) {
  Scene scene;
  const synthetic::DemoNodes nodes = synthetic::build_demo_scene(scene, preset);
  FibreSource s;
  s.name = std::string("demo ") + synthetic::hair_preset_name(preset);
  s.mesh = scene.find(nodes.head)->as<MeshData>();
  s.guides = scene.find(nodes.guides)->as<GuideSetData>();
  s.volume_strands = scene.find(nodes.hair)->as<StrandSetData>();
  s.volume_from = "the demo's hairstyle";
  return s;
}

FibreSource scene_fibre_source(const Scene& scene, const std::string& name) {
  FibreSource s;
  s.name = name;
  const NodeId mesh = first_scalp_mesh(scene);
  if (!mesh) throw std::runtime_error(name + ": no mesh with a scalp-labelled region");
  s.mesh = scene.find(mesh)->as<MeshData>();
  s.guides = guides_for(scene, mesh);
  if (!s.guides) throw std::runtime_error(name + ": no guide set with guides");
  if (const Node* hair = scene.first_of_kind(NodeKind::StrandSet)) {
    s.volume_strands = hair->as<StrandSetData>();
    if (s.volume_strands) s.volume_from = "strand set '" + hair->name + "'";
  }
  return s;
}

FibreJobResult run_fibre_job(const FibreSource& source, const FibreJobOptions& options,
                             JobProgress* progress, FibreGenerator* generator) {
  FibreGenerator own;
  FibreGenerator& g = generator ? *generator : own;
  const GroomDescription& d = options.description;
  FibreJobResult r;
  r.scalp_area_m2 = labelled_area(*source.mesh, d.scalp_label);
  set_job_status(progress, "growing fibres");
  const auto t0 = Clock::now();
  // A volume given is used as it is: one growth inside it, as the studio regrows after edits.
  if (options.contain && options.volume) {
    r.volume = options.volume;
    r.volume_from = "the given volume";
    grow(source, d, r.volume.get(), g, r);
    r.roots = g.roots().size();
    r.roots_ms = ms_since(t0);
    r.inside_before = r.inside_after = geom::hair_volume_inside_fraction(*r.volume, r.fibres);
    return r;
  }
  grow(source, d, nullptr, g, r);
  r.roots = g.roots().size();
  r.roots_ms = ms_since(t0);
  if (!options.contain) return r;
  if (!is_closed(source.mesh)) {
    r.note = source.name + " is not a closed mesh, so fibres are not kept inside a hair volume";
    return r;
  }
  set_job_fraction(progress, 0.3);
  throw_if_cancelled(progress);
  set_job_status(progress, "building the hair volume");
  const auto t1 = Clock::now();
  const StrandSetData& around = source.volume_strands ? *source.volume_strands : r.fibres;
  r.volume =
      std::make_shared<const geom::HairVolume>(geom::build_hair_volume(*source.mesh, around));
  r.volume_from = source.volume_strands ? source.volume_from : "the fibres themselves";
  r.inside_before = geom::hair_volume_inside_fraction(*r.volume, r.fibres);
  set_job_fraction(progress, 0.7);
  throw_if_cancelled(progress);
  set_job_status(progress, "growing fibres inside the hair volume");
  grow(source, d, r.volume.get(), g, r);
  r.inside_after = geom::hair_volume_inside_fraction(*r.volume, r.fibres);
  r.volume_ms = ms_since(t1);
  set_job_fraction(progress, 1.0);
  return r;
}

}  // namespace ss::groom
