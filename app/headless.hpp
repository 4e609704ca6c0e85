#pragma once
// Headless rendering through the offscreen context: snapshots of exactly what the window shows,
// and the demo run used when no display exists.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/capture/capture_composite.hpp"
#include "core/io/png_image.hpp"
#include "panels/studio_context.hpp"

namespace ss {

struct SnapshotRequest {
  std::string demo;  // preset name, or empty when `project` is set
  std::filesystem::path project;
  std::filesystem::path capture;  // a capture folder (docs/capture-folder.md)
  // Imported (as detected) into the scene before the snapshot; with no other source, into an
  // empty scene.
  std::vector<std::filesystem::path> imports;
  // A time-of-flight capture (docs/scan-format.md) scanned into an empty scene before the
  // snapshot (Scan workspace), with this many refinement iterations.
  std::filesystem::path scan;
  int scan_iterations = 7;
  Workspace workspace = Workspace::Groom;
  int camera = -1;                       // look through this rig camera
  std::optional<Eigen::Vector3f> orbit;  // azimuth (deg), elevation (deg), distance (m)
  int width = 1280, height = 720;
  bool ui = true;  // false: the viewport picture alone
  // Capture workspace: show camera `camera`'s picture instead of the 3D view, with these layers.
  bool image_view = false;
  CaptureLayerToggles layers;
  bool compute_maps = false;  // compute orientation maps before the snapshot
  bool fibres = false;        // grow fibres from the guides before the snapshot (groom)
  // Animate workspace: bake the hair under `track` (a motion preset, or a pose-track file added
  // to the scene) and show this frame, with the tips of 12 spread guides trailed when `trails`.
  std::optional<double> animate_frame;
  // How strands are drawn (default: the workspace's own style); Gaussians with or without the
  // 2D Mip filter.
  std::optional<StrandStyle> strand_style;
  // Fit workspace (a capture): fit `fit_strands` strands for 2 x fit_iteration iterations and
  // take the snapshot while the run is paused after iteration fit_iteration.
  std::optional<int> fit_iteration;
  std::size_t fit_strands = 1000;
  // Fit workspace (a capture): score every strand set of the scene (the ground truth, imports)
  // against the capture and show them side by side.
  bool score_sets = false;
  bool mip_filter = true;
  std::string track = "shake";
  bool trails = false;
};

struct SnapshotTimings {
  double context_ms = 0, scene_ms = 0, render_ms = 0, total_ms = 0;
  std::string renderer;
};

// Renders the request; throws std::runtime_error (or FileError) with a one-line reason.
Image8 render_snapshot(const SnapshotRequest& request, SnapshotTimings* timings = nullptr);

// Writes a snapshot of every workspace of the demo to `out_dir` plus report.md / report.json
// with timings. Returns a process exit code.
int run_headless_demo(const std::filesystem::path& out_dir, const std::string& preset, int width,
                      int height);

}  // namespace ss
