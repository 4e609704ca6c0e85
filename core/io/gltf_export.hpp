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

// A baked animation written with the scene. The rigid nodes (the head and bust) hang under one
// "Head motion" node whose rotation and translation are animated (LINEAR, one key per frame), so
// each keeps its rest placement and moves by the pose. Strand points cannot be animated in glTF
// except through morph targets (one target per frame, every one weighted in every frame), which
// viewers handle poorly at hundreds of frames; the strands are therefore a flipbook: one LINES node
// per frame, sharing one index buffer, whose scale is 1 during its frame and 0 otherwise (STEP).
struct GltfAnimation {
  double frames_per_second = 30.0;
  std::vector<NodeId> rigid_nodes;  // scene nodes moved by the pose (world' = pose * world)
  std::vector<Eigen::Quaternionf> rotations;  // per frame, world from head
  std::vector<Eigen::Vector3f> translations;  // per frame, metres
  std::string strands_name = "Hair";
  // Per frame, world coordinates, all with the offsets of the first; may be empty.
  std::vector<std::shared_ptr<const StrandSetData>> strand_frames;
  NodeId replaces = 0;  // scene node the strand frames stand for (not written at rest)
};

// What write_gltf wrote, for the message the studio and the CLI print.
struct GltfExportSummary {
  std::size_t meshes = 0, strand_sets = 0, cameras = 0, triangles = 0, segments = 0;
  std::size_t animated_frames = 0;
  std::vector<std::string> notes;  // things glTF cannot hold (principal point offsets, ...)
};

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
