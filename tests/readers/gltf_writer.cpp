// Writes glTF files through the studio's own writer (write_gltf, the code behind File ▸ Export and
// the Animate workspace's export) for the reader checks in tests/readers, and a JSON sidecar with
// what the studio put in each file, in studio world coordinates (metres, y up):
//   readers_gltf_writer OUT_DIR [--small]
// Files: demo_straight.glb / .gltf (the demo scene: head, hair, guides, cameras),
// demo_straight_guides.glb (without the hair) and demo_straight_guides_blender.glb (the same with
// the Blender preset: glTF stays metres / y up, the asset's extras record the preset),
// tetra_hair.glb (a small mesh and two strands) and tetra_animated.glb (a baked animation).
// --small leaves out demo_straight.glb / .gltf (10000 fibres, a million points).
#include "core/io/gltf_export.hpp"
#include "core/synthetic/demo_scene.hpp"
#include "support/tetra_scene.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;

namespace ss {
namespace {

// Up to `count` roots spread over the set, in world coordinates.
json roots_of(const StrandSetData& s, const Eigen::Matrix4f& world, std::size_t count) {
  json roots = json::array();
  const std::size_t n = s.strand_count();
  const std::size_t step = std::max<std::size_t>(1, n / std::max<std::size_t>(1, count));
  for (std::size_t i = 0; i < n && roots.size() < count; i += step) {
    const Eigen::Vector3f r = (world * s.root(i).homogeneous()).head<3>();
    roots.push_back({r.x(), r.y(), r.z()});
  }
  return roots;
}

// What the file holds per strand set, as the studio sees it.
json describe(const Scene& scene, const GltfExportOptions& options) {
  const std::vector<NodeId> written = exported_nodes(scene, options);
  json sets = json::array();
  for (NodeId id : scene.order()) {
    const Node* node = scene.find(id);
    if (std::find(written.begin(), written.end(), id) == written.end()) continue;
    const StrandSetData* s = nullptr;
    if (auto strands = node->as<StrandSetData>()) s = strands.get();
    if (auto guides = node->as<GuideSetData>()) s = &guides->curves;
    if (!s) continue;
    sets.push_back({{"name", node->name},
                    {"strands", s->strand_count()},
                    {"points", s->point_count()},
                    {"roots", roots_of(*s, scene.world_matrix(id), 16)}});
  }
  return sets;
}

int run(const fs::path& dir, bool small) {
  fs::create_directories(dir);
  json sidecar = json::object();
  auto write = [&](const std::string& name, const Scene& scene, const GltfExportOptions& options,
                   const GltfAnimation* animation) {
    const GltfExportSummary s = write_gltf(dir / name, scene, options, animation);
    std::cout << "wrote " << name << " (" << s.meshes << " meshes, " << s.strand_sets
              << " strand sets, " << s.cameras << " cameras, " << s.animated_frames
              << " animated frames)\n";
    sidecar[name] = {{"preset", options.preset.name},
                     {"strand_sets", animation ? json::array() : describe(scene, options)}};
  };

  Scene demo;
  synthetic::build_demo_scene(demo, synthetic::HairPreset::Straight, 1);
  if (!small) {
    write("demo_straight.glb", demo, {}, nullptr);
    write("demo_straight.gltf", demo, {}, nullptr);
  }
  // The demo without its 10000 fibres (a million points), for readers that are slow on them.
  GltfExportOptions guides;
  guides.nodes = {"Head", "Guides", "Cameras"};
  write("demo_straight_guides.glb", demo, guides, nullptr);
  guides.preset = *find_export_preset("blender");
  write("demo_straight_guides_blender.glb", demo, guides, nullptr);

  Scene tetra = test::tetra_and_hair_scene();
  write("tetra_hair.glb", tetra, {}, nullptr);

  GltfAnimation a;
  NodeId hair = 0;
  for (NodeId id : tetra.order()) {
    if (tetra.find(id)->name == "Tetra") a.rigid_nodes.push_back(id);
    if (tetra.find(id)->name == "Hair") hair = id;
  }
  a.replaces = hair;
  const auto rest = tetra.find(hair)->as<StrandSetData>();
  for (int f = 0; f < 4; ++f) {
    a.rotations.push_back(
        Eigen::Quaternionf(Eigen::AngleAxisf(0.1f * f, Eigen::Vector3f::UnitY())));
    a.translations.push_back(Eigen::Vector3f(0, 0.01f * f, 0));
    auto frame = std::make_shared<StrandSetData>(*rest);
    frame->positions.array() += 0.02f * f;
    a.strand_frames.push_back(frame);
  }
  write("tetra_animated.glb", tetra, {}, &a);

  std::ofstream(dir / "gltf_writer.json") << sidecar.dump(2) << "\n";
  return 0;
}

}  // namespace
}  // namespace ss

int main(int argc, char** argv) {
  const bool small = argc == 3 && std::string(argv[2]) == "--small";
  if (argc != 2 && !small) {
    std::cerr << "usage: readers_gltf_writer OUT_DIR [--small]\n";
    return 2;
  }
  try {
    return ss::run(argv[1], small);
  } catch (const std::exception& e) {
    std::cerr << "readers_gltf_writer: " << e.what() << "\n";
    return 1;
  }
}
