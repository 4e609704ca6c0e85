#include "core/io/export_options.hpp"
#include "core/io/text_words.hpp"

#include <algorithm>
#include <stdexcept>

namespace ss {

const std::vector<ExportPreset>& export_presets() {
  static const std::vector<ExportPreset> table = {
      {"studio", "Strand Studio: metres, y up", 1.0, 'y'},
      {"blender", "Blender: metres, z up", 1.0, 'z'},
      {"unreal", "Unreal Engine: centimetres, z up", 0.01, 'z'},
      {"maya", "Maya: centimetres, y up", 0.01, 'y'},
      {"houdini", "Houdini: metres, y up", 1.0, 'y'},
  };
  return table;
}

const ExportPreset* find_export_preset(std::string_view name) {
  for (const ExportPreset& p : export_presets())
    if (p.name == name) return &p;
  return nullptr;
}

std::string export_preset_names() {
  const auto& table = export_presets();
  std::string out;
  for (std::size_t i = 0; i < table.size(); ++i)
    out += (i == 0 ? "" : i + 1 == table.size() ? " or " : ", ") + table[i].name;
  return out;
}

Eigen::Matrix4d studio_to_file(const ExportPreset& preset) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (preset.up == 'z') {
    m.block<3, 3>(0, 0) << 1, 0, 0,  //
        0, 0, -1,                    //
        0, 1, 0;
  }
  m.block<3, 3>(0, 0) /= preset.metres_per_unit;
  return m;
}

namespace {

bool visible_in_scene(const Scene& scene, const Node& node) {
  for (const Node* n = &node; n; n = n->parent ? scene.find(n->parent) : nullptr)
    if (!n->visible) return false;
  return true;
}

bool named_or_under_named(const Scene& scene, const Node& node,
                          const std::vector<std::string>& names) {
  for (const Node* n = &node; n; n = n->parent ? scene.find(n->parent) : nullptr)
    if (std::find(names.begin(), names.end(), n->name) != names.end()) return true;
  return false;
}

}  // namespace

std::vector<NodeId> exported_nodes(const Scene& scene, const SceneExportOptions& options) {
  for (const std::string& name : options.nodes) {
    bool found = false;
    for (NodeId id : scene.order()) found = found || scene.find(id)->name == name;
    if (!found) {
      std::string known;
      for (NodeId id : scene.order())
        known += (known.empty() ? "" : ", ") + (quote_token(scene.find(id)->name));
      throw std::invalid_argument("no node named " + quote_token(name) + " (the scene has " +
                                  (known.empty() ? std::string("no nodes") : known) + ")");
    }
  }
  std::vector<NodeId> out;
  for (NodeId id : scene.order()) {
    const Node& node = *scene.find(id);
    if (options.only_visible && !visible_in_scene(scene, node)) continue;
    if (!options.nodes.empty() && !named_or_under_named(scene, node, options.nodes)) continue;
    out.push_back(id);
  }
  return out;
}

}  // namespace ss
