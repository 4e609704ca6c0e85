#pragma once
// The Groom workspace: guide tools in the viewport, fibres regrown from the guides after every
// edit, and the hair volume whose outer surface guides are drawn on. Both regrowing and the
// volume run as jobs.
#include "app/workspace_host.hpp"
#include "core/groom/groom.hpp"
#include "panels/groom_panel.hpp"

namespace ss {

class GroomWorkspace final : public WorkspaceModule, public GroomCommands {
 public:
  static constexpr WorkspaceInfo kInfo{Workspace::Groom, "Groom", "groom",
                                       "guides drawn on the surface, fibres grown from them"};
  static ViewSettings view_defaults();
  explicit GroomWorkspace(WorkspaceHost& host);

  const WorkspaceInfo& info() const override { return kInfo; }
  void on_scene_replaced() override;
  std::vector<NodeId> referenced_nodes() const override;
  void tick(double now, bool active) override;
  void on_job_finished(const JobOutcome& outcome) override;
  bool busy() const override { return state_.regenerating || state_.building_volume; }
  void draw_panel(const Rect& rect) override;
  bool tool_owns_mouse() const override { return state_.tool != GroomTool::Select; }
  void handle_viewport_tool(const ViewportFrame& frame) override;
  void draw_viewport_overlay(const ViewportFrame& frame) override;
  void adjust_view_settings(ViewSettings& settings) const override;
  const std::vector<Shortcut>& shortcuts() const override { return shortcuts_; }
  nlohmann::json save_state() const override;
  void load_state(const nlohmann::json& state) override;
  void reset_state() override;

  // GroomCommands
  void generate_fibres() override;
  void build_hair_surface() override;
  void post(Message::Level level, std::string text) override { host_.post(level, text); }

  GroomViewState& state() { return state_; }

 private:
  GroomPanelContext panel_context();
  // Regrows the fibres when the guides or the fibre options changed.
  void update_fibres();
  void make_shortcuts();

  WorkspaceHost& host_;
  GroomViewState state_;
  JobId fibre_job_ = 0, volume_job_ = 0;
  std::shared_ptr<groom::FibreGenerator> fibre_generator_;
  std::vector<Shortcut> shortcuts_;
};

}  // namespace ss
