#pragma once
// One entry point for writing a scene or a strand set to the artists' tools: the format follows
// the extension (.gltf / .glb through write_gltf, .usda through write_usda; strand formats through
// write_strands), the preset says which tool's units and axes. Used by `export`, `convert`,
// `groom --out`, `simulate --out` and File ▸ Export.
#include "core/io/export_options.hpp"
#include "core/scene/baked_animation.hpp"
#include "core/scene/scene.hpp"

#include <filesystem>
#include <string>

namespace ss {

// True when export_scene writes the extension of `path` (.gltf, .glb, .usda).
bool is_scene_export_file(const std::filesystem::path& path);

// Writes the scene (the nodes options pick) with an optional baked animation. Throws FileError
// naming the file for another extension, nothing to write or a failed write, and
// std::invalid_argument (as FileError) for an unknown node name or an inconsistent animation.
ExportSummary export_scene(const std::filesystem::path& path, const Scene& scene,
                           const SceneExportOptions& options,
                           const BakedAnimation* animation = nullptr);

// The strands moved into the preset's file axes and units: positions and thickness scaled by
// 1 / metres_per_unit, z-up presets rotated (x, y, z) -> (x, -z, y); root normals rotated.
StrandSetData strands_in_file_axes(const StrandSetData& strands, const ExportPreset& preset);

// Writes one strand set (studio coordinates: metres, y up) to any strand or scene format. Scene
// formats get a scene of one strand set node called `name`; strand formats get
// strands_in_file_axes, and a .hair file records the preset in its info field.
ExportSummary export_strands(const std::filesystem::path& path, const StrandSetData& strands,
                             const std::string& name, const ExportPreset& preset);

}  // namespace ss
