#pragma once
// A capture in the scene graph: a "Cameras" rig node whose ImageLayer children hold each
// camera's planes (hair mask, body mask, orientation, variance), plus the ground-truth strands
// and the head mesh when the folder has them.
#include "core/capture/capture_folder.hpp"
#include "core/jobs/job_progress.hpp"
#include "core/scene/scene.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ss {

// The planes of one camera found under a rig node; null where the camera has none.
struct CameraLayers {
  std::shared_ptr<const ImageLayerData> hair_mask, body_mask, orientation, variance;
  NodeId hair_mask_node = 0, body_mask_node = 0, orientation_node = 0, variance_node = 0;
};

// The ImageLayer children of `rig` that belong to camera `camera` (the last one of each
// semantic wins).
CameraLayers find_camera_layers(const Scene& scene, NodeId rig, int camera);

// Adds the layer under `rig`, or replaces the payload of the camera's existing layer of the same
// semantic. The node is named "<camera name> <semantic>". Returns its id.
NodeId set_camera_layer(Scene& scene, NodeId rig, ImageLayerData layer);

// Planes of one view read from a capture folder. Orientation becomes radians (bin · π / 180),
// masks 0..1 (value > 127 is 1), variance stays radians squared. Planes of cameras with lens
// distortion are undistorted (nearest neighbour), so every plane in the scene is the image of the
// camera's ideal pinhole, the one Camera::project describes.
struct CaptureViewPlaneFiles {
  std::optional<ImageLayerData> hair_mask, body_mask, orientation, variance;
};
// Reads the plane files of view `view`; a file that cannot be read, has the wrong size for the
// camera, or holds values out of range (bins above 179, negative or non-finite variance) is left
// out with one line in `problems` naming the file.
CaptureViewPlaneFiles read_capture_view_planes(const CaptureFolder& folder, std::size_t view,
                                               std::vector<std::string>& problems);

struct CaptureNodes {
  NodeId rig = 0, ground_truth = 0, head = 0;
};
// Adds the capture to `scene` through its ordinary add() (the caller owns undo): the rig, every
// readable plane as a layer under it, "Ground truth" strands and "Head". `progress`
// receives the fraction done and returns false to cancel (std::runtime_error "cancelled").
// Unreadable planes, strands or meshes are reported in `problems` and left out.
CaptureNodes add_capture_to_scene(Scene& scene, const CaptureFolder& folder,
                                  std::vector<std::string>& problems,
                                  const std::function<bool(double)>& progress = {});

// A capture folder as a scene (cameras, photos, masks, maps, ground truth and head when present):
// scan_capture_folder then add_capture_to_scene. What was wrong with the folder's files goes to
// `problems`; `progress` (may be null) gets status, fraction and cancel (std::runtime_error).
Scene read_capture_scene(const std::filesystem::path& folder, std::vector<std::string>& problems,
                         JobProgress* progress = nullptr);

}  // namespace ss
