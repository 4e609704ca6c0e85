#pragma once
// The Fit workspace: the strand fit of the open capture folder (fit::prepare_fit and run_fit, as
// the `fit` command runs them) as a job with pause, resume and cancel between iterations,
// snapshots of the strands and of one view's orientation error, and P/R/F against the capture's
// ground truth while it runs.
#include "app/workspace_host.hpp"
#include "panels/fit_panel.hpp"

namespace ss {

class FitWorkspace final : public WorkspaceModule, public FitCommands {
 public:
  static constexpr WorkspaceInfo kInfo{Workspace::Fit, "Fit", "fit",
                                       "fit strands to the open capture's maps, masks and hull"};
  static ViewSettings view_defaults();
  explicit FitWorkspace(WorkspaceHost& host);

  const WorkspaceInfo& info() const override { return kInfo; }
  void on_scene_replaced() override;
  std::vector<NodeId> referenced_nodes() const override;
  void tick(double now, bool active) override;
  void on_job_finished(const JobOutcome& outcome) override;
  bool busy() const override { return state_.running || state_.finding_head || state_.scoring; }
  void draw_panel(const Rect& rect) override;
  void draw_viewport_overlay(const ViewportFrame& frame) override;
  const Scene* display_scene() const override { return display_.get(); }
  std::uint64_t display_version() const override { return display_version_; }
  void adjust_view_settings(ViewSettings& settings) const override;
  const std::vector<Shortcut>& shortcuts() const override { return shortcuts_; }
  nlohmann::json save_state() const override;
  void load_state(const nlohmann::json& state) override;
  void reset_state() override;

  // FitCommands
  void start_fit() override;
  void set_fit_paused(bool paused) override;
  void cancel_fit() override;
  void find_head() override;
  void score_sets() override;
  void post(Message::Level level, std::string text) override { host_.post(level, text); }

  FitViewState& state() { return state_; }
  // The options the next run uses, as the panel has them (the capture, the hair mesh node).
  fit::FitJobOptions job_options() const;

 private:
  FitPanelContext panel_context();
  // Shows the fit's latest snapshot (or the initialisation) in the "Fit" strand set.
  void update_fit_strands();
  void finish_fit(const FitRun& run);
  // Puts a found head into the scene: the head node's new payload, or a new node.
  void place_head(const fit::CaptureHead& head, NodeId replaced);
  // The scene with every compared set in its own colour while colour by set is on.
  void update_display();

  WorkspaceHost& host_;
  FitViewState state_;
  JobId fit_job_ = 0;
  JobId head_job_ = 0, score_job_ = 0;
  std::shared_ptr<Scene> display_;
  std::uint64_t display_version_ = 0, display_scene_version_ = 0;
  std::vector<NodeId> display_sets_;
  std::vector<Shortcut> shortcuts_;
};

}  // namespace ss
