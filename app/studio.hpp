#pragma once
// The studio: one scene, its undo stack, the job runner, autosave and settings, and the UI that
// panels draw each frame. The same Studio draws the window and the headless snapshots.
#include <atomic>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>

#include "app/settings.hpp"
#include "core/groom/groom.hpp"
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

class Studio final : public StudioCommands {
 public:
  Studio(RenderEngine& engine, StudioOptions options);
  ~Studio() override;

  Scene& scene() { return scene_; }
  UndoStack& undo() { return undo_; }
  JobRunner& jobs() { return jobs_; }
  ViewportState& viewport() { return viewport_; }
  Workspace workspace() const { return workspace_; }
  void set_workspace(Workspace w) { workspace_ = w; }
  const StudioSettings& settings() const { return settings_; }
  void set_key_bindings(const KeyBindings& keys) { keys_ = keys; }

  // Replaces the scene with the demo (synchronously); throws std::invalid_argument for an unknown
  // preset name.
  void load_demo_now(const std::string& preset, std::uint64_t seed = 1);
  // Replaces the scene with a project (synchronously); on error leaves everything as it was and
  // returns false with the reason in `error`.
  bool open_project_now(const std::filesystem::path& path, std::string* error);
  // Replaces the scene with a capture folder (synchronously); false with the reason in `error`.
  bool open_capture_now(const std::filesystem::path& folder, std::string* error);
  CaptureViewState& capture() { return capture_; }
  const std::deque<Message>& messages() const { return messages_; }
  // A job is composing the Capture view's camera picture or computing maps.
  bool capture_busy() const { return capture_.composing || capture_.computing_maps; }

  // Lays out and draws every panel; call between ImGui::NewFrame() and ImGui::Render().
  void build_ui();
  // Renders only the viewport picture (no UI) into the engine's target at width x height.
  void render_viewport(int width, int height);
  // Runs finished jobs' completions and autosave. `now` in seconds, `user_active` when input
  // arrived.
  void tick(double now, bool user_active);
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

  // StudioCommands
  void new_scene() override;
  void load_demo(const std::string& preset) override;
  void open_project(const std::filesystem::path& path) override;
  void save_project(const std::filesystem::path& path) override;
  void open_capture(const std::filesystem::path& folder) override;
  void export_gltf(const std::filesystem::path& path) override;
  void generate_fibres() override;
  void build_hair_surface() override;
  GroomViewState& groom() { return groom_; }
  // A job is regrowing fibres or building the hair volume.
  bool groom_busy() const { return groom_.regenerating || groom_.building_volume; }
  void compute_orientation_maps() override;
  void bake_animation() override;
  void export_animation(const std::filesystem::path& path, const std::string& format) override;
  void import_pose_track(const std::filesystem::path& path) override;
  void train_inertial_model() override;
  void load_inertial_model(const std::filesystem::path& path) override;
  void save_inertial_model(const std::filesystem::path& path) override;
  void start_fit() override;
  void set_fit_paused(bool paused) override;
  void cancel_fit() override;
  FitViewState& fit() { return fit_; }
  void open_scan_capture(const std::filesystem::path& folder) override;
  void start_scan() override;
  void cancel_scan() override;
  void show_scan_refined(bool refined) override;
  void send_scan_to_groom() override;
  ScanViewState& scan() { return scan_; }
  bool scan_busy() const { return scan_.running; }
  bool fit_busy() const { return fit_.running; }
  AnimateViewState& animate() { return animate_; }
  bool animate_busy() const { return animate_.baking || animate_.exporting || animate_.training; }
  // Shows frame `frame` of the bake (clamped) in the Animate workspace.
  void show_animation_frame(double frame);
  const std::filesystem::path& project_path() const override { return project_path_; }
  void request_quit() override;
  void frame_selection() override;
  void frame_all() override;
  void delete_selection() override;
  void post(Message::Level level, std::string text) override;

 private:
  StudioContext context();
  void replace_scene(Scene&& scene, std::filesystem::path path);
  void install_demo(Scene&& demo, const std::string& preset);
  void install_project(Scene&& scene, const std::filesystem::path& path,
                       const nlohmann::json& state);
  void handle_shortcuts();
  void install_capture(Scene&& scene, const std::filesystem::path& folder,
                       std::vector<std::string> problems);
  // Starts composing the camera picture when what it shows changed.
  void update_capture_picture();
  // Regrows the fibres when the guides or the fibre options changed.
  void update_fibres();
  // The track the bake follows: the preset, or the scene's first pose track.
  PoseTrackData animation_track(std::string* error) const;
  // Frame f of the bake in full (rebuilt from its guides when beyond the budget).
  std::shared_ptr<const StrandSetData> animation_frame(const AnimationCache& cache, std::size_t f);
  // Advances playback to `now` (seconds) and keeps the scene as drawn in step.
  void update_animation(double now);
  void update_animation_display();
  // Shows the fit's latest snapshot (or the initialisation) in the "Fit" strand set.
  void update_fit_strands();
  void finish_fit(const FitRun& run);
  void finish_scan(std::shared_ptr<const scan::ScanResult> result);
  void draw_modals();
  nlohmann::json studio_state() const;
  void apply_studio_state(const nlohmann::json& state);
  void apply_groom_state(const nlohmann::json& groom);

  RenderEngine& engine_;
  StudioOptions options_;
  StudioSettings settings_;
  Scene scene_;
  UndoStack undo_{scene_};
  JobRunner jobs_;
  Workspace workspace_ = Workspace::Groom;
  ViewportState viewport_;
  FileDialogState file_dialog_;
  CaptureViewState capture_;
  GroomViewState groom_;
  AnimateViewState animate_;
  FitViewState fit_;
  ScanViewState scan_;
  std::mutex follower_mutex_;
  std::uint64_t capture_requested_key_ = 0;
  JobId compose_job_ = 0, maps_job_ = 0, fibre_job_ = 0, volume_job_ = 0, bake_job_ = 0,
        export_job_ = 0, fit_job_ = 0, train_job_ = 0, scan_job_ = 0;
  std::shared_ptr<groom::FibreGenerator> fibre_generator_;
  KeyBindings keys_;
  std::deque<Message> messages_;
  std::filesystem::path project_path_;
  std::unique_ptr<AutosaveStore> autosave_;
  bool offer_restore_ = false;
  bool quit_pending_ = false, quit_confirmed_ = false;
  bool busy_loading_ = false;
  JobId load_job_ = 0;
  double last_input_ = 0, last_autosave_ = 0;
  std::uint64_t autosaved_version_ = 0;
  std::atomic<bool> autosave_running_{false};
};

}  // namespace ss
