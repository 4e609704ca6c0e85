#pragma once
// The Capture workspace: the capture folder the scene was opened from, orientation maps computed
// from its photos, and each camera's picture with layers, composed as jobs off the UI thread.
#include "app/workspace_host.hpp"
#include "panels/capture_panel.hpp"

namespace ss {

class CaptureWorkspace final : public WorkspaceModule, public CaptureCommands {
 public:
  static constexpr WorkspaceInfo kInfo{
      Workspace::Capture, "Capture", "capture",
      "cameras, photos, masks and orientation maps of a capture folder"};
  static ViewSettings view_defaults();
  explicit CaptureWorkspace(WorkspaceHost& host);

  const WorkspaceInfo& info() const override { return kInfo; }
  void on_scene_replaced() override;
  void tick(double now, bool active) override;
  void on_job_finished(const JobOutcome& outcome) override;
  bool busy() const override { return state_.composing || state_.computing_maps; }
  void draw_panel(const Rect& rect) override;
  bool replaces_viewport() const override { return state_.image_view; }
  void draw_viewport_replacement(const Rect& rect) override;
  void adjust_view_settings(ViewSettings& settings) const override;
  const std::vector<Shortcut>& shortcuts() const override { return shortcuts_; }
  nlohmann::json save_state() const override;
  void load_state(const nlohmann::json& state) override;
  void reset_state() override;

  // The scene now holds the capture folder `folder`, with the problems found reading it.
  void on_capture_opened(const std::filesystem::path& folder, std::vector<std::string> problems);

  // CaptureCommands
  void open_capture(const std::filesystem::path& folder) override { host_.open_capture(folder); }
  void compute_orientation_maps() override;
  void find_head() override;
  void post(Message::Level level, std::string text) override { host_.post(level, text); }

  CaptureViewState& state() { return state_; }
  const CaptureViewState& state() const { return state_; }

 private:
  CapturePanelContext panel_context();
  // Starts composing the camera picture when what it shows changed.
  void update_capture_picture();

  WorkspaceHost& host_;
  CaptureViewState state_;
  std::uint64_t requested_key_ = 0;
  JobId compose_job_ = 0, maps_job_ = 0;
  std::vector<Shortcut> shortcuts_;
};

}  // namespace ss
