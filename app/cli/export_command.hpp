#pragma once
// `strand-studio export (--project P | --demo STYLE | --capture DIR) --out FILE`: a whole scene
// (meshes with labels, strand and guide sets, cameras) to glTF/GLB or USD text for Blender,
// Unreal, Maya or Houdini (core/io/scene_export.hpp); the File menu's Export writes the same way.
#include "app/cli/subcommand.hpp"

namespace ss::cli {

// The declaration of export for the subcommand table.
const Subcommand& export_subcommand();
inline constexpr const char* kExportUsage =
    "strand-studio export (--project P | --demo STYLE | --capture DIR) --out FILE.glb|.gltf|.usda "
    "[--nodes NAME,...] [--preset NAME] [--hidden] [--track T --frames N]";
inline constexpr const char* kExportSummary =
    "write a scene to glTF/GLB or USD for Blender, Unreal, Maya or Houdini";

}  // namespace ss::cli
