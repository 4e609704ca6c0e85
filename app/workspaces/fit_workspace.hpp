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
  bool busy() const override { return state_.running; }
  void draw_panel(const Rect& rect) override;
  void draw_viewport_overlay(const ViewportFrame& frame) override;
  const std::vector<Shortcut>& shortcuts() const override { return shortcuts_; }
  nlohmann::json save_state() const override;
  void load_state(const nlohmann::json& state) override;
  void reset_state() override;

  // FitCommands
  void start_fit() override;
  void set_fit_paused(bool paused) override;
  void cancel_fit() override;
  void post(Message::Level level, std::string text) override { host_.post(level, text); }

  FitViewState& state() { return state_; }
  // The options the next run uses, as the panel has them (the capture, the hair mesh node).
  fit::FitJobOptions job_options() const;

 private:
  FitPanelContext panel_context();
  // Shows the fit's latest snapshot (or the initialisation) in the "Fit" strand set.
  void update_fit_strands();
  void finish_fit(const FitRun& run);

  WorkspaceHost& host_;
  FitViewState state_;
  JobId fit_job_ = 0;
  std::vector<Shortcut> shortcuts_;
};

}  // namespace ss
