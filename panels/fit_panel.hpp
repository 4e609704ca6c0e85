#pragma once
// The Fit workspace's panel and error inset: what they show and what they ask for.
#include "core/fit/fit_pipeline.hpp"
#include "core/fit/fit_scores.hpp"
#include "core/io/png_image.hpp"
#include "core/metrics/strand_metrics.hpp"
#include "core/scene/scene.hpp"
#include "panels/workspace_module.hpp"

#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace ss {

// A strand fit in progress, shared by the fit job (which writes) and the UI (which reads under
// `mutex`); pause and pause_at are read by the job between iterations.
struct FitRun {
  mutable std::mutex mutex;
  int iterations = 0;
  std::vector<fit::FitTerms> history;  // per completed iteration
  std::vector<double> seconds;         // wall time per iteration
  // P/R/F at 2/20, 3/30, 4/40 against the ground truth, with the iteration they were taken at.
  std::vector<std::pair<int, std::vector<PrfScore>>> prf;
  std::shared_ptr<const StrandSetData> initial;  // the initialisation (snapshot 0)
  std::shared_ptr<const StrandSetData> latest;   // strands of the latest snapshot
  int latest_iteration = 0;
  std::uint64_t latest_version = 0;  // bumps with every snapshot
  Image8 error_image;  // orientation error of a snapshot in view error_view (heat, RGB)
  std::uint64_t error_version = 0;
  int error_view = 0;
  double error_mean_degrees = 0;
  std::string status;
  std::atomic<bool> paused{false};
  std::atomic<int> pause_at{-1};  // the job pauses itself after this iteration (-1: never)
  std::atomic<int> error_view_request{0};
  std::atomic<bool> at_pause{false};  // the job is waiting in a pause
};

// One strand set scored against the open capture.
struct FitSetScore {
  NodeId node = 0;
  std::string name;
  fit::StrandSetScore score;
  std::uint64_t image_version = 0;  // texture key of its error image
};

// What the Fit workspace runs and shows; the Fit module owns it.
struct FitViewState {
  // What the next run fits, with the fit's defaults (fit::FitJobOptions); the capture folder is
  // the Capture workspace's, the hair surface the mesh node below.
  fit::FitJobOptions job;
  NodeId hair_mesh_node = 0;  // a scene mesh as the hair surface; 0: the masks' visual hull
  // A scene mesh as the head (labelled: as it is; else aligned and labelled when the fit
  // starts); 0: the capture's own (head.obj aligned and labelled, else the template fitted).
  NodeId head_node = 0;
  bool finding_head = false;  // Find head / Align to capture is running
  // Strand sets scored against the capture side by side (another tool's fit, the fit itself),
  // each drawn in its own colour while colour_by_set is on.
  std::vector<NodeId> compared;
  std::vector<FitSetScore> scores;
  bool scoring = false;
  bool color_by_set = true;
  int error_view = 0;
  std::shared_ptr<FitRun> run;
  bool running = false;
  bool preparing = false;  // reading the capture and building the problem
  bool show_before = false;
  bool show_error_image = true;  // inset in the viewport
  NodeId fit_node = 0;           // the "Fit" strand set the run updates
  std::shared_ptr<const StrandSetData> initial;
  std::uint64_t shown_version = 0;
  std::uint64_t error_texture_version = 0;
  bool has_ground_truth = false;
};

// What the Fit panel asks of its module.
class FitCommands : public MessageSink {
 public:
  // Fits strands to the open capture folder's maps, masks and hull as a job: start (or
  // restart), pause and resume, cancel.
  virtual void start_fit() = 0;
  virtual void set_fit_paused(bool paused) = 0;
  virtual void cancel_fit() = 0;
  // As a job: the head node aligned to the capture and its scalp labelled from the masks (one
  // undo step), or without a head node the capture's head found and added as a node.
  virtual void find_head() = 0;
  // As a job: P/R/F against the capture's ground truth and the error image of the error view
  // for every compared strand set.
  virtual void score_sets() = 0;
};

// The display colour of compared set `index` (linear RGB), one table for panel and viewport.
Eigen::Vector3f compared_set_color(std::size_t index);

struct FitPanelContext {
  Scene& scene;
  RenderEngine& engine;
  ViewportState& viewport;
  FitViewState& fit;
  FitCommands& commands;
  const std::filesystem::path& capture_folder;  // the capture the fit reads; empty: none open
};

void draw_fit_view(FitPanelContext& ctx, const Rect& rect);
// The orientation-error image of one view, inset in the viewport.
void draw_fit_overlay(FitPanelContext& ctx, ImVec2 origin, float width);

}  // namespace ss
