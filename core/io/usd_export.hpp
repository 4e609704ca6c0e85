#pragma once
// USD text layers (.usda) of what the scene shows, written by the project (no USD library): strand
// and guide sets as UsdGeomBasisCurves (linear, curveVertexCounts, points, per-vertex widths
// tapering root to tip, primvars displayColor, groom_guide, groom_id and groom_root_uv as in
// Unreal's groom schema), meshes as UsdGeomMesh with their region labels as GeomSubsets, camera
// rigs as UsdGeomCamera, and a baked animation as time samples. The layer metadata carries
// upAxis, metersPerUnit and timeCodesPerSecond from the preset; coordinates are written in the
// preset's axes and units (studio_to_file).
#include "core/io/animation_file.hpp"
#include "core/io/export_options.hpp"
#include "core/scene/baked_animation.hpp"
#include "core/scene/scene.hpp"

#include <filesystem>
#include <memory>

namespace ss {

// Writes the scene to `path` (.usda) atomically. Throws FileError for another extension, an
// empty export or a failed write; std::invalid_argument for an inconsistent animation.
ExportSummary write_usda(const std::filesystem::path& path, const Scene& scene,
                         const SceneExportOptions& options = {},
                         const BakedAnimation* animation = nullptr);

// The streaming form used by open_animation_file for ".usda".
std::unique_ptr<AnimationFileWriter> open_usda_animation(const std::filesystem::path& path,
                                                         const Scene& scene,
                                                         const SceneExportOptions& options,
                                                         const AnimationFileLayout& layout);

}  // namespace ss
