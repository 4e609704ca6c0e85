#pragma once
// The Scan workspace's panel: what it shows and what it asks for.
#include "core/scan/scan_pipeline.hpp"
#include "core/scene/scene.hpp"
#include "core/scene/undo_stack.hpp"
#include "panels/workspace_module.hpp"

#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace ss {

// A scan running as a job: what the Scan workspace shows while it runs, and its result.
struct ScanRun {
  mutable std::mutex mutex;
  std::string stage;  // "average", "register", ... (core/scan/scan_pipeline.hpp)
  double stage_fraction = 0;
  std::vector<double> eps_cm;  // ε before refinement, then after each iteration
  std::shared_ptr<const scan::ScanResult> result;
  std::uint64_t version = 0;  // bumps with every change above
};

// What the Scan workspace runs and shows; the Scan module owns it.
struct ScanViewState {
  std::filesystem::path folder;  // the time-of-flight capture (docs/scan-format.md)
  int views = 0, frames = 0;     // of the capture, once read
  bool has_truth = false;
  scan::ScanOptions options;
  std::shared_ptr<ScanRun> run;
  bool running = false;
  bool show_refined = true;  // the views after refinement, else as rigidly registered
  bool show_views = true;    // the per-view average meshes, else only the final mesh
  bool show_hair = true;     // hair region marked (label colours)
  std::shared_ptr<const scan::ScanResult> result;  // of the last finished scan
  // Per view of the result, its mesh and place as registered and as refined (output frame);
  // null meshes for views left out.
  std::vector<std::shared_ptr<const MeshData>> registered_meshes, refined_meshes;
  std::vector<Transform> registered_places, refined_places;
  NodeId group_node = 0;           // "Scan" group: the views and the mesh
  std::vector<NodeId> view_nodes;  // per view, 0 when left out
  NodeId mesh_node = 0;
  bool shown_refined = true;  // what the view nodes show now
};

// What the Scan panel asks of its module.
class ScanCommands : public MessageSink {
 public:
  // Reads a time-of-flight capture folder's layout (not the frames).
  virtual void open_scan_capture(const std::filesystem::path& folder) = 0;
  // Runs the scan of the open time-of-flight capture as a job (progress, cancel); its views
  // and mesh go to the scene in one undo step.
  virtual void start_scan() = 0;
  virtual void cancel_scan() = 0;
  // Shows the scan's views as registered or as refined (a view setting, not an edit).
  virtual void show_scan_refined(bool refined) = 0;
  // Makes the scan mesh the surface guides are drawn on: the other meshes are hidden and the
  // Groom workspace opens (one undo step).
  virtual void send_scan_to_groom() = 0;
};

struct ScanPanelContext {
  Scene& scene;
  UndoStack& undo;
  ViewportState& viewport;
  FileDialogState& file_dialog;
  ScanViewState& scan;
  ScanCommands& commands;
};

void draw_scan_view(ScanPanelContext& ctx, const Rect& rect);

}  // namespace ss
