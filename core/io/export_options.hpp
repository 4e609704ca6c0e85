#pragma once
// What a scene export writes and for which tool: the node filter, the preset (units and up axis
// of the tool that opens the file) and the summary every writer returns. Shared by the glTF and
// USD writers, the `export`, `convert`, `groom` and `simulate` commands and File ▸ Export.
#include "core/scene/scene.hpp"

#include <Eigen/Core>

#include <string>
#include <string_view>
#include <vector>

namespace ss {

// Units and up axis of a destination. The studio works in metres with y up; a preset says how
// the file's coordinates relate: file = studio_to_file(preset) * studio.
struct ExportPreset {
  std::string name;              // "studio", "blender", "unreal", "maya", "houdini"
  std::string description;       // for help text: "Blender: metres, z up"
  double metres_per_unit = 1.0;  // 0.01: the file is in centimetres
  char up = 'y';                 // 'y' or 'z'
};

// Every preset, the studio's own (metres, y up) first.
const std::vector<ExportPreset>& export_presets();
// The preset named `name` (lower case), or nullptr.
const ExportPreset* find_export_preset(std::string_view name);
// "studio, blender, unreal, maya or houdini", for messages.
std::string export_preset_names();
// The linear map from studio world (metres, y up) to the preset's file coordinates: a scale by
// 1 / metres_per_unit, and for z up the rotation (x, y, z) -> (x, -z, y) (right-handed, what
// Blender's glTF importer does).
Eigen::Matrix4d studio_to_file(const ExportPreset& preset);

struct SceneExportOptions {
  bool meshes = true, strands = true, guides = true, cameras = true;
  bool only_visible = true;  // skip hidden nodes (and nodes under hidden parents)
  // Names of the nodes to write, each with its descendants; empty: every node.
  std::vector<std::string> nodes;
  ExportPreset preset = export_presets().front();
};

// What a writer wrote, for the message the studio and the CLI print.
struct ExportSummary {
  std::size_t meshes = 0, strand_sets = 0, cameras = 0, triangles = 0, segments = 0;
  std::size_t animated_frames = 0;
  std::vector<std::string> notes;  // what the format cannot hold, presets not applied, ...
};

// The nodes an export writes, in scene order: those `options.nodes` names (and their
// descendants; all when empty), visible when `only_visible`. Kind filters are the writers'.
// Throws std::invalid_argument naming a requested node that the scene does not have.
std::vector<NodeId> exported_nodes(const Scene& scene, const SceneExportOptions& options);

}  // namespace ss
