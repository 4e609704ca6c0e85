#pragma once
// glTF 2.0 export (tinygltf) of what the scene shows: meshes as TRIANGLES, each strand set and
// guide set as one LINES primitive with indices, camera rigs as perspective camera nodes.
// Metres, y up (glTF's own axes), so files open as they look in the studio.
#include "core/io/export_options.hpp"
#include "core/scene/baked_animation.hpp"
#include "core/scene/scene.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace ss {

// glTF is metres and y up by definition, and every importer converts to its own axes (Blender's
// turns y up into z up), so a preset does not change the coordinates: it is recorded in the
// asset's extras ("preset", "source_units", "source_up") for tools that read them.
using GltfExportOptions = SceneExportOptions;

// How glTF holds a BakedAnimation: the rigid nodes hang under one "Head motion" node whose
// rotation and translation are animated (LINEAR, one key per frame). Strand points cannot be
// animated in glTF except through morph targets (one target per frame, every one weighted in every
// frame), which viewers handle poorly at hundreds of frames; the strands are therefore a flipbook:
// one LINES node per frame, sharing one index buffer, whose scale is 1 during its frame and 0
// otherwise (STEP).
using GltfAnimation = BakedAnimation;

using GltfExportSummary = ExportSummary;

// Writes the scene to `path` atomically: binary GLB for ".glb", JSON with the buffer embedded as
// a data URI for ".gltf". Each exported node keeps its name and its world transform (as a
// matrix). Strand points carry COLOR_0 when the set has colours. Cameras take yfov from fy and
// the image height and aspectRatio from the image size; glTF looks down -z with y up, so each
// camera node is the COLMAP camera-to-world pose turned by 180° about its x axis. Throws
// FileError for another extension, an empty export or a failed write. With `animation`, also
// writes it as the file's one animation ("Baked"); throws std::invalid_argument when its arrays
// disagree in length, a frame's layout differs from the first, or a value is not finite.
GltfExportSummary write_gltf(const std::filesystem::path& path, const Scene& scene,
                             const GltfExportOptions& options = {},
                             const GltfAnimation* animation = nullptr);

}  // namespace ss
