#pragma once
// The Animate workspace: the bake of the hairstyle under the head-pose track (a job with progress
// and cancel), playback at display rate from the bake's cache, the scene as drawn at the current
// frame, the learned inertial model, the import of pose tracks and the export of the frames.
#include <mutex>

#include "app/workspace_host.hpp"
#include "panels/animate_panel.hpp"

namespace ss {

class AnimateWorkspace final : public WorkspaceModule, public AnimateCommands {
 public:
  static constexpr WorkspaceInfo kInfo{Workspace::Animate, "Animate", "animate",
                                       "head-driven hair dynamics baked, played and exported"};
  static ViewSettings view_defaults();
  explicit AnimateWorkspace(WorkspaceHost& host);

  const WorkspaceInfo& info() const override { return kInfo; }
  void on_scene_replaced() override;
  std::vector<NodeId> referenced_nodes() const override;
  void tick(double now, bool active) override;
  void on_job_finished(const JobOutcome& outcome) override;
  bool busy() const override;
  void draw_panel(const Rect& rect) override;
  void draw_viewport_overlay(const ViewportFrame& frame) override;
  const Scene* display_scene() const override { return state_.display.get(); }
  std::uint64_t display_version() const override { return state_.display_version; }
  const std::vector<Shortcut>& shortcuts() const override { return shortcuts_; }
  nlohmann::json save_state() const override;
  void load_state(const nlohmann::json& state) override;
  void reset_state() override;

  // AnimateCommands
  void bake_animation() override;
  void export_animation(const std::filesystem::path& path, const std::string& format) override;
  void train_inertial_model() override;
  void load_inertial_model(const std::filesystem::path& path) override;
  void save_inertial_model(const std::filesystem::path& path) override;
  void import_pose_track(const std::filesystem::path& path) override;
  void post(Message::Level level, std::string text) override { host_.post(level, text); }

  AnimateViewState& state() { return state_; }
  // Shows frame `frame` of the bake (clamped).
  void show_animation_frame(double frame);

 private:
  AnimatePanelContext panel_context();
  // The track the bake follows: the preset, or the scene's first pose track.
  PoseTrackData animation_track(std::string* error) const;
  // Frame f of the bake in full (rebuilt from its guides when beyond the budget).
  std::shared_ptr<const StrandSetData> animation_frame(const AnimationCache& cache, std::size_t f);
  // Advances playback to `now` (seconds) and keeps the scene as drawn in step.
  void update_animation(double now, bool active);
  void update_animation_display();
  void export_scene_animation(const std::filesystem::path& path,
                              std::shared_ptr<const AnimationCache> cache, bool all);
  void export_frame_files(const std::filesystem::path& path,
                          std::shared_ptr<const AnimationCache> cache, const std::string& format);
  void make_shortcuts();

  WorkspaceHost& host_;
  AnimateViewState state_;
  std::mutex follower_mutex_;
  JobId bake_job_ = 0, export_job_ = 0, train_job_ = 0;
  std::vector<Shortcut> shortcuts_;
};

}  // namespace ss
