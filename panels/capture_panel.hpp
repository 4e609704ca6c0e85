#pragma once
// The Capture workspace's panel and camera picture: what they show and what they ask for.
#include "core/capture/capture_composite.hpp"
#include "core/scene/scene.hpp"
#include "panels/workspace_module.hpp"

#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace ss {

// The composed picture of one camera and the planes behind it, made by the studio's job.
struct CapturePicture {
  std::uint64_t key = 0;  // capture_picture_key() of the inputs it was made from
  int camera = -1;
  Image8 picture;  // RGB, the blended layers
  std::shared_ptr<const Image8> photo;
  std::string photo_path;
  std::vector<float> strand_angle;          // empty when no strands were projected
  std::vector<std::uint8_t> mesh_coverage;  // empty when no mesh was projected
  std::vector<float> orientation_error;     // empty without strands and a map
  double mean_error_degrees = std::numeric_limits<double>::quiet_NaN();
  std::size_t error_pixels = 0;
  std::string problem;  // why a layer is missing (unreadable photo, ...), empty when none
};

// What the Capture workspace shows; the Capture module owns it.
struct CaptureViewState {
  bool image_view = false;  // the viewport shows the camera picture instead of the 3D view
  int camera = 0;           // camera of the first rig
  CaptureLayerToggles toggles;
  float zoom = 0.f;                    // screen pixels per image pixel, 0 = fit the viewport
  Eigen::Vector2f centre{-1.f, -1.f};  // image point at the viewport centre, < 0 = image centre
  std::shared_ptr<const CapturePicture> picture;
  std::uint64_t picture_version = 0;  // bumps with every new picture
  bool composing = false;
  bool computing_maps = false;
  std::filesystem::path folder;       // capture folder last opened
  std::vector<std::string> problems;  // reported while opening it
};

// What the Capture panel asks of its module.
class CaptureCommands : public MessageSink {
 public:
  // Replaces the scene with a capture folder (docs/capture-folder.md), as a job.
  virtual void open_capture(const std::filesystem::path& folder) = 0;
  // Computes orientation maps for every camera with a photograph, as a job; replaces existing
  // maps in one undo step.
  virtual void compute_orientation_maps() = 0;
  // The capture's scalp-labelled head (head.obj aligned to the masks, else the template fitted
  // to them) added to the scene as a job, one undo step: the Fit workspace's Find head.
  virtual void find_head() = 0;
};

struct CapturePanelContext {
  Scene& scene;
  RenderEngine& engine;
  ViewportState& viewport;
  FileDialogState& file_dialog;
  CaptureViewState& capture;
  CaptureCommands& commands;
};

void draw_capture_view(CapturePanelContext& ctx, const Rect& rect);
// The Capture workspace's camera picture, drawn in the viewport's place.
void draw_camera_image(CapturePanelContext& ctx, const Rect& rect);
// Camera `camera` of the scene's first rig (and that rig's id), or nullptr.
const Camera* capture_camera(const Scene& scene, int camera, NodeId* rig_id);
// Identifies everything the camera picture depends on: when it changes, the module composes
// the picture again. 0 when there is no such camera.
std::uint64_t capture_picture_key(const Scene& scene, const CaptureViewState& state);

}  // namespace ss
