#pragma once
// The studio: one scene, its undo stack, the job runner, autosave and settings, the workspace
// modules the registry makes, and the shell UI that panels draw each frame. The same Studio draws
// the window and the headless snapshots.
#include <imgui.h>

#include <atomic>
#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "app/settings.hpp"
#include "app/workspace_host.hpp"
#include "core/io/autosave_store.hpp"
#include "core/jobs/job_runner.hpp"
#include "core/scene/scene.hpp"
#include "core/scene/undo_stack.hpp"
#include "panels/studio_context.hpp"
#include "render/engine.hpp"

namespace ss {

struct StudioOptions {
  std::filesystem::path config_dir;    // empty: settings are neither read nor written
  std::filesystem::path autosave_dir;  // empty: no autosave (headless runs)
  unsigned worker_threads = 1;
};

class Studio final : public StudioCommands, public WorkspaceHost {
 public:
  Studio(RenderEngine& engine, StudioOptions options);
  ~Studio() override;

  // WorkspaceHost
  Scene& scene() override { return scene_; }
  UndoStack& undo() override { return undo_; }
  JobRunner& jobs() override { return jobs_; }
  RenderEngine& engine() override { return engine_; }
  ViewportState& viewport() override { return viewport_; }
  FileDialogState& file_dialog() override { return file_dialog_; }
  ImportDialogState& import_dialog() { return import_dialog_; }
  Workspace workspace() const override { return workspace_; }
  void set_workspace(Workspace w) override { workspace_ = w; }
  WorkspaceModule& module(Workspace w) override;
  // The workspace modules in the registry's order.
  const std::vector<WorkspaceModule*>& workspaces() const { return module_list_; }

  const StudioSettings& settings() const { return settings_; }
  void set_key_bindings(const KeyBindings& keys) { keys_ = keys; }
  const KeyBindings& key_bindings() const { return keys_; }
  // The studio's own shortcuts (file, edit, view); each workspace has its table too.
  const std::vector<Shortcut>& shortcuts() const { return shortcuts_; }
  // Runs the first shortcut of the active workspace's table, then the studio's, that matches
  // `event`; returns whether one did.
  bool dispatch_shortcut(const KeyEvent& event);

  // Replaces the scene with the demo (synchronously); throws std::invalid_argument for an unknown
  // preset name.
  void load_demo_now(const std::string& preset, std::uint64_t seed = 1);
  // Replaces the scene with a project (synchronously); on error leaves everything as it was and
  // returns false with the reason in `error`.
  bool open_project_now(const std::filesystem::path& path, std::string* error);
  // Replaces the scene with a capture folder (synchronously); false with the reason in `error`.
  bool open_capture_now(const std::filesystem::path& folder, std::string* error);
  // Imports a file (synchronously) as import_file does; on error leaves the scene as it was and
  // returns false with the reason in `error`.
  bool import_now(const std::filesystem::path& path, const ImportOptions& options, NodeId bind_mesh,
                  std::string* error);
  const std::deque<Message>& messages() const { return messages_; }

  // Lays out and draws every panel; call between ImGui::NewFrame() and ImGui::Render().
  void build_ui();
  // Renders only the viewport picture (no UI) into the engine's target at width x height.
  void render_viewport(int width, int height);
  // Runs finished jobs' completions, the workspaces' ticks and autosave. `now` in seconds,
  // `user_active` when input arrived.
  void tick(double now, bool user_active);
  // A workspace has work under way (a job, regrowing, playback).
  bool workspaces_busy() const;
  // Jobs running, a scene loading or the camera moving: keep drawing frames.
  bool wants_continuous_frames() const;
  // A scene is being loaded by a job (demo or project) and not yet installed.
  bool loading() const { return busy_loading_; }
  bool quit_requested() const { return quit_confirmed_; }
  // A crashed session left autosaved work; the UI offers it until restored or discarded.
  bool restore_offered() const { return offer_restore_; }
  bool restore_autosave(std::string* error);
  void discard_autosave();
  // Persists settings and closes the autosave session cleanly.
  void shutdown(int window_width, int window_height);
  // Told to stop without a user to ask (SIGTERM, SIGHUP, SIGINT): unsaved edits are autosaved
  // now and kept for the next start to offer; quit_requested() is true afterwards and
  // shutdown() keeps that autosave. Returns what happened, for the log.
  std::string quit_on_signal(const char* signal_name);
  // The studio section a project saved now would hold (view, and each workspace's state).
  nlohmann::json studio_state() const;
  // UI scale (text and widget sizes), 0.5 .. 3; kept in the settings.
  float ui_scale() const override { return settings_.ui_scale; }
  void set_ui_scale(float scale) override;

  // StudioCommands
  void new_scene() override;
  void load_demo(const std::string& preset) override;
  void open_project(const std::filesystem::path& path) override;
  void save_project(const std::filesystem::path& path) override;
  void open_capture(const std::filesystem::path& folder) override;
  void request_import(std::vector<std::filesystem::path> paths) override;
  void import_file(const std::filesystem::path& path, const ImportOptions& options,
                   NodeId bind_mesh = 0) override;
  void export_scene(const std::filesystem::path& path, const ExportPreset& preset) override;
  const std::filesystem::path& project_path() const override { return project_path_; }
  void request_quit() override;
  void frame_selection() override;
  void frame_all() override;
  void delete_selection() override;
  void post(Message::Level level, std::string text) override;

  template <class T>
  T& module() {
    return module_of<T>();
  }

 private:
  StudioContext context();
  void replace_scene(Scene&& scene, std::filesystem::path path);
  void install_demo(Scene&& demo, const std::string& preset);
  void install_project(Scene&& scene, const std::filesystem::path& path,
                       const nlohmann::json& state);
  void install_capture(Scene&& scene, const std::filesystem::path& folder,
                       std::vector<std::string> problems);
  // The options with the meshes guides may bind to: node `bind_mesh`, or every mesh for 0.
  ImportOptions with_bind_candidates(ImportOptions options, NodeId bind_mesh) const;
  // Adds an import's payload to the scene as one undo step and selects it.
  void install_import(const ImportResult& result);
  // Starts reading the preview of the next waiting file, when the dialog is free.
  void preview_next_import();
  void make_shortcuts();
  void handle_shortcuts();
  void apply_ui_scale();
  void draw_modals();
  void draw_restore_modal();
  void draw_quit_modal();
  void open_project_dialog();
  void save_project_dialog(bool always_ask);
  void apply_studio_state(const nlohmann::json& state);
  void apply_view_state(const nlohmann::json& state);
  void apply_workspace_state(WorkspaceModule& module, const nlohmann::json* state);
  void autosave_if_idle(double now);

  RenderEngine& engine_;
  StudioOptions options_;
  StudioSettings settings_;
  Scene scene_;
  UndoStack undo_{scene_};
  JobRunner jobs_;
  Workspace workspace_ = Workspace::Groom;
  ViewportState viewport_;
  FileDialogState file_dialog_;
  ImportDialogState import_dialog_;
  JobId inspect_job_ = 0;
  std::vector<std::unique_ptr<WorkspaceModule>> modules_;
  std::vector<WorkspaceModule*> module_list_;
  std::vector<Shortcut> shortcuts_;
  KeyBindings keys_;
  std::deque<Message> messages_;
  std::filesystem::path project_path_;
  std::unique_ptr<AutosaveStore> autosave_;
  bool offer_restore_ = false;
  bool quit_pending_ = false, quit_confirmed_ = false;
  bool keep_autosave_on_exit_ = false;
  bool busy_loading_ = false;
  JobId load_job_ = 0;
  double last_input_ = 0, last_autosave_ = 0;
  std::uint64_t autosaved_version_ = 0;
  std::atomic<bool> autosave_running_{false};
  float applied_ui_scale_ = 0;
  std::optional<ImGuiStyle> base_style_;
};

}  // namespace ss
