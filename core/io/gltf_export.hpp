#pragma once
// glTF 2.0 export (tinygltf) of what the scene shows: meshes as TRIANGLES, each strand set and
// guide set as one LINES primitive with indices, camera rigs as perspective camera nodes.
// Metres, y up (glTF's own axes), so files open as they look in the studio.
#include "core/scene/scene.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace ss {

struct GltfExportOptions {
  bool meshes = true, strands = true, guides = true, cameras = true;
  bool only_visible = true;  // skip hidden nodes (and nodes under hidden parents)
};

// What write_gltf wrote, for the message the studio and the CLI print.
struct GltfExportSummary {
  std::size_t meshes = 0, strand_sets = 0, cameras = 0, triangles = 0, segments = 0;
  std::vector<std::string> notes;  // things glTF cannot hold (principal point offsets, ...)
};

// Writes the scene to `path` atomically: binary GLB for ".glb", JSON with the buffer embedded as
// a data URI for ".gltf". Each exported node keeps its name and its world transform (as a
// matrix). Strand points carry COLOR_0 when the set has colours. Cameras take yfov from fy and
// the image height and aspectRatio from the image size; glTF looks down -z with y up, so each
// camera node is the COLMAP camera-to-world pose turned by 180° about its x axis. Throws
// FileError for another extension, an empty export or a failed write.
GltfExportSummary write_gltf(const std::filesystem::path& path, const Scene& scene,
                             const GltfExportOptions& options = {});

}  // namespace ss
