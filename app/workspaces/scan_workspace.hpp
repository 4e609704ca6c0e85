#pragma once
// The Scan workspace: a time-of-flight capture (docs/scan-format.md) to one labelled mesh of body
// and hairstyle, as a job with progress and cancel; its views and mesh in the scene.
#include "app/workspace_host.hpp"
#include "panels/scan_panel.hpp"

namespace ss {

class ScanWorkspace final : public WorkspaceModule, public ScanCommands {
 public:
  static constexpr WorkspaceInfo kInfo{Workspace::Scan, "Scan", "scan",
                                       "a time-of-flight capture to one body and hair mesh"};
  static ViewSettings view_defaults();
  explicit ScanWorkspace(WorkspaceHost& host);

  const WorkspaceInfo& info() const override { return kInfo; }
  void on_scene_replaced() override;
  std::vector<NodeId> referenced_nodes() const override;
  void on_job_finished(const JobOutcome& outcome) override;
  bool busy() const override { return state_.running; }
  void draw_panel(const Rect& rect) override;
  const std::vector<Shortcut>& shortcuts() const override { return shortcuts_; }
  nlohmann::json save_state() const override;
  void load_state(const nlohmann::json& state) override;
  void reset_state() override;

  // ScanCommands
  void open_scan_capture(const std::filesystem::path& folder) override;
  void start_scan() override;
  void cancel_scan() override;
  void show_scan_refined(bool refined) override;
  void send_scan_to_groom() override;
  void post(Message::Level level, std::string text) override { host_.post(level, text); }

  ScanViewState& state() { return state_; }

 private:
  void finish_scan(std::shared_ptr<const scan::ScanResult> result);

  WorkspaceHost& host_;
  ScanViewState state_;
  JobId scan_job_ = 0;
  std::vector<Shortcut> shortcuts_;
};

}  // namespace ss
