// The Studio's groom work: fibres regrown from the guides after every edit, and the hair volume
// whose outer surface guides are drawn on. Both run as jobs.
#include <chrono>
#include <cstring>

#include "app/studio.hpp"
#include "panels/panels.hpp"

namespace ss {

namespace {

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  return (h ^ (v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2))) * 0x100000001b3ull;
}

template <class T>
std::uint64_t bits(const T& v) {
  std::uint64_t out = 0;
  std::memcpy(&out, &v, std::min(sizeof(T), sizeof(out)));
  return out;
}

NodeId find_fibres(const Scene& scene, NodeId remembered) {
  if (remembered && scene.contains(remembered) &&
      scene.find(remembered)->kind == NodeKind::StrandSet)
    return remembered;
  for (NodeId id : scene.nodes_of_kind(NodeKind::StrandSet))
    if (scene.find(id)->name == "Fibres") return id;
  return 0;
}

}  // namespace

void Studio::generate_fibres() {
  const Node* guides = scene_.first_of_kind(NodeKind::GuideSet);
  if (!guides || !scalp_mesh_node(scene_)) {
    post(Message::Warning, "fibres need a guide set and a mesh with a scalp");
    return;
  }
  groom_.fibres_node = find_fibres(scene_, groom_.fibres_node);
  undo_.begin("Generate fibres");
  for (NodeId id : scene_.nodes_of_kind(NodeKind::StrandSet))
    if (id != groom_.fibres_node && scene_.find(id)->visible) scene_.set_visible(id, false);
  if (!groom_.fibres_node)
    groom_.fibres_node =
        scene_.add("Fibres", std::make_shared<const StrandSetData>(StrandSetData::uniform(0, 2)));
  scene_.set_visible(groom_.fibres_node, true);
  undo_.commit();
  groom_.fibres_live = true;
  groom_.fibres_key = 0;
}

void Studio::update_fibres() {
  if (!groom_.fibres_live || groom_.regenerating) return;
  groom_.fibres_node = find_fibres(scene_, groom_.fibres_node);
  if (!groom_.fibres_node) return;
  const Node* guides_node = scene_.first_of_kind(NodeKind::GuideSet);
  const NodeId mesh_id = scalp_mesh_node(scene_);
  if (!guides_node || !mesh_id) return;
  auto guides = guides_node->as<GuideSetData>();
  auto mesh = scene_.find(mesh_id)->as<MeshData>();
  if (!guides || !mesh || guides->curves.strand_count() == 0) return;
  groom::GroomDescription d;
  d.fibre_count = static_cast<std::size_t>(std::max(1, groom_.fibre_count));
  d.root_seed = groom_.root_seed;
  d.binding = groom_.binding;
  d.fibres = groom_.fibres;
  d.fibres.points = 100;
  std::uint64_t key = 0xcbf29ce484222325ull;
  for (std::uint64_t v :
       {bits(guides.get()), bits(mesh.get()), bits(groom_.volume.get()), bits(d.fibre_count),
        bits(d.root_seed), bits(d.binding.weighting), bits(d.binding.neighbours),
        bits(d.fibres.clump), bits(d.fibres.clump_profile), bits(d.fibres.frizz),
        bits(d.fibres.frizz_wavelength), bits(d.fibres.length_variation), bits(d.fibres.seed)})
    key = mix(key, v);
  if (key == groom_.fibres_key) return;
  groom_.fibres_key = key;
  groom_.regenerating = true;
  if (!fibre_generator_) fibre_generator_ = std::make_shared<groom::FibreGenerator>();
  auto generator = fibre_generator_;
  auto volume = groom_.volume;
  const NodeId target = groom_.fibres_node;
  fibre_job_ = jobs_.submit(
      "Fibres", [this, generator, mesh, guides, d, volume, target](JobProgress&) -> JobCompletion {
        const auto start = std::chrono::steady_clock::now();
        auto fibres = std::make_shared<const StrandSetData>(
            generator->generate(mesh, *guides, d, volume.get()));
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count();
        return [this, fibres, target, ms] {
          groom_.regenerating = false;
          groom_.last_fibre_ms = ms;
          if (!scene_.contains(target)) return;
          undo_.untracked([&] { scene_.set_payload(target, fibres); });
        };
      });
}

void Studio::build_hair_surface() {
  if (groom_.building_volume) return;
  const NodeId mesh_id = scalp_mesh_node(scene_);
  std::shared_ptr<const StrandSetData> strands;
  for (NodeId id : scene_.nodes_of_kind(NodeKind::StrandSet)) {
    const Node& n = *scene_.find(id);
    if (n.visible && id != groom_.fibres_node)
      if (auto s = n.as<StrandSetData>(); s && s->strand_count() > 0) {
        strands = s;
        break;
      }
  }
  if (!mesh_id || !strands) {
    post(Message::Warning, "the hair surface needs a head mesh with a scalp and visible strands");
    return;
  }
  auto head = scene_.find(mesh_id)->as<MeshData>();
  groom_.building_volume = true;
  volume_job_ =
      jobs_.submit("Hair surface", [this, head, strands](JobProgress& progress) -> JobCompletion {
        progress.set_status("voxelising strands");
        auto volume =
            std::make_shared<const geom::HairVolume>(geom::build_hair_volume(*head, *strands));
        return [this, volume] {
          groom_.building_volume = false;
          groom_.volume = volume;
          undo_.begin("Build hair surface");
          for (NodeId id : scene_.nodes_of_kind(NodeKind::Mesh))
            if (scene_.find(id)->name == "Hair surface") scene_.remove(id);
          scene_.add("Hair surface", volume->surface);
          undo_.commit();
          post(Message::Info, "Built the hair surface: " +
                                  std::to_string(volume->surface->mesh.n_faces()) + " triangles");
        };
      });
}

}  // namespace ss
