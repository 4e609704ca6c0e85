#include "app/studio.hpp"

#include <imgui.h>

#include <stdexcept>

#include "core/io/gltf_export.hpp"
#include "core/io/project_file.hpp"
#include "core/synthetic/demo_scene.hpp"
#include "panels/panels.hpp"
#include "render/scene_bounds.hpp"

namespace ss {

namespace {

// A consistent copy of the scene for a job on another thread: payloads are shared, immutable.
std::shared_ptr<Scene> snapshot_of(const Scene& scene) {
  auto copy = std::make_shared<Scene>(scene);
  copy->set_observer(nullptr);
  return copy;
}

}  // namespace

Studio::Studio(RenderEngine& engine, StudioOptions options)
    : engine_(engine), options_(std::move(options)), jobs_(std::max(1u, options_.worker_threads)) {
  std::string warning;
  settings_ = load_settings(options_.config_dir, &warning);
  if (!warning.empty()) post(Message::Warning, warning);
  workspace_ = settings_.workspace;
  for (int i = 0; i < kWorkspaceCount; ++i) viewport_.settings[i] = settings_.view[i];
  if (!settings_.last_directory.empty()) file_dialog_.directory = settings_.last_directory;
  viewport_.orbit.azimuth = 0.55f;
  viewport_.orbit.elevation = 0.12f;
  if (!options_.autosave_dir.empty()) {
    try {
      autosave_ = std::make_unique<AutosaveStore>(options_.autosave_dir);
      autosave_->begin_session();
      offer_restore_ = autosave_->has_recoverable();
    } catch (const std::exception& e) {
      post(Message::Warning, std::string("autosave disabled: ") + e.what());
      autosave_.reset();
    }
  }
}

Studio::~Studio() {
  jobs_.cancel_all();
}

StudioContext Studio::context() {
  return {scene_,   undo_,  jobs_,    engine_, *this, workspace_, viewport_, file_dialog_,
          capture_, groom_, animate_, fit_,    scan_, messages_,  keys_};
}

void Studio::post(Message::Level level, std::string text) {
  messages_.push_back({level, std::move(text)});
  while (messages_.size() > 200) messages_.pop_front();
}

void Studio::replace_scene(Scene&& scene, std::filesystem::path path) {
  jobs_.cancel_all();
  scene_.set_observer(nullptr);
  scene_ = std::move(scene);
  scene_.set_observer(&undo_);
  undo_.clear();
  project_path_ = std::move(path);
  autosaved_version_ = scene_.version();
  engine_.collect_garbage(scene_);
  viewport_.rig_camera = -1;
  capture_.picture.reset();
  capture_.camera = 0;
  capture_.problems.clear();
  capture_requested_key_ = 0;
  groom_.guide = groom_.point = -1;
  groom_.fibres_node = 0;
  groom_.fibres_key = 0;
  groom_.volume.reset();
  groom_.surfaces.reset();
  groom_.scalp.reset();
  fibre_generator_.reset();
  animate_.cache.reset();
  animate_.display.reset();
  animate_.shown_strands.reset();
  animate_.shown_frame = -1;
  animate_.playing = false;
  animate_.frame = 0;
  animate_.trail_guides.clear();
  ++animate_.display_version;
  fit_.run.reset();
  fit_.fit_node = 0;
  fit_.initial.reset();
  fit_.shown_version = 0;
  frame_all();
}

void Studio::load_demo_now(const std::string& preset_name, std::uint64_t seed) {
  synthetic::HairPreset preset;
  if (!synthetic::parse_hair_preset(preset_name, &preset))
    throw std::invalid_argument("unknown demo style '" + preset_name +
                                "' (expected straight, wavy or curly)");
  Scene demo;
  synthetic::build_demo_scene(demo, preset, seed);
  install_demo(std::move(demo), preset_name);
}

void Studio::install_demo(Scene&& demo, const std::string& preset) {
  replace_scene(std::move(demo), {});
  post(Message::Info, "Loaded the " + preset + " demo");
}

void Studio::install_project(Scene&& scene, const std::filesystem::path& path,
                             const nlohmann::json& state) {
  replace_scene(std::move(scene), path);
  apply_studio_state(state);
  post(Message::Info, "Opened " + path.string());
}

bool Studio::open_project_now(const std::filesystem::path& path, std::string* error) {
  Scene loaded;
  try {
    const nlohmann::json state = ss::load_project(path, loaded);
    install_project(std::move(loaded), path, state);
    return true;
  } catch (const std::exception& e) {
    if (error) *error = e.what();
    return false;
  }
}

void Studio::new_scene() {
  replace_scene(Scene{}, {});
  post(Message::Info, "New scene");
}

void Studio::load_demo(const std::string& preset) {
  if (busy_loading_) return;
  busy_loading_ = true;
  load_job_ =
      jobs_.submit("Demo " + preset, [this, preset](JobProgress& progress) -> JobCompletion {
        auto demo = std::make_shared<Scene>();
        synthetic::HairPreset p;
        if (!synthetic::parse_hair_preset(preset, &p))
          throw std::invalid_argument("unknown demo style '" + preset + "'");
        progress.set_status("growing hair");
        synthetic::build_demo_scene(*demo, p, 1);
        progress.set_fraction(1.0);
        return [this, demo, preset] {
          busy_loading_ = false;
          install_demo(std::move(*demo), preset);
        };
      });
}

void Studio::open_project(const std::filesystem::path& path) {
  if (busy_loading_) return;
  busy_loading_ = true;
  file_dialog_.directory = path.parent_path();
  load_job_ = jobs_.submit("Open " + path.filename().string(),
                           [this, path](JobProgress& progress) -> JobCompletion {
                             progress.set_status("reading");
                             auto loaded = std::make_shared<Scene>();
                             auto state = std::make_shared<nlohmann::json>();
                             *state = ss::load_project(path, *loaded);
                             return [this, loaded, state, path] {
                               busy_loading_ = false;
                               install_project(std::move(*loaded), path, *state);
                             };
                           });
}

void Studio::save_project(const std::filesystem::path& path) {
  auto snapshot = snapshot_of(scene_);
  const std::uint64_t version = scene_.version();
  const nlohmann::json state = studio_state();
  file_dialog_.directory = path.parent_path();
  jobs_.submit("Save " + path.filename().string(),
               [this, snapshot, state, path, version](JobProgress& progress) -> JobCompletion {
                 ProjectSaveOptions options;
                 options.on_progress = [&progress](std::size_t done, std::size_t total) {
                   if (progress.cancelled()) throw std::runtime_error("save cancelled");
                   progress.set_fraction(total ? static_cast<double>(done) / total : 1.0);
                 };
                 ss::save_project(*snapshot, path, state, options);
                 return [this, path, version] {
                   project_path_ = path;
                   // Edits made while the save ran are not in the file: stay dirty then.
                   if (scene_.version() == version) undo_.mark_saved();
                   if (autosave_) autosave_->discard();
                   post(Message::Info, "Saved " + path.string());
                 };
               });
}

void Studio::export_gltf(const std::filesystem::path& path) {
  auto snapshot = snapshot_of(scene_);
  file_dialog_.directory = path.parent_path();
  jobs_.submit("Export " + path.filename().string(),
               [this, snapshot, path](JobProgress& progress) -> JobCompletion {
                 progress.set_status("writing");
                 const GltfExportSummary s = write_gltf(path, *snapshot);
                 return [this, s, path] {
                   post(Message::Info, "Exported " + path.string() + ": " +
                                           std::to_string(s.meshes) + " meshes, " +
                                           std::to_string(s.strand_sets) + " strand sets, " +
                                           std::to_string(s.cameras) + " cameras");
                   for (const std::string& note : s.notes) post(Message::Warning, note);
                 };
               });
}

void Studio::request_quit() {
  if (undo_.dirty() && scene_.size() > 0)
    quit_pending_ = true;
  else
    quit_confirmed_ = true;
}

void Studio::frame_selection() {
  Bounds b;
  for (NodeId id : scene_.selection()) b.extend(node_bounds(scene_, id));
  if (b.empty()) b = scene_bounds(scene_, true);
  viewport_.rig_camera = -1;
  viewport_.orbit.frame(b);
}

void Studio::frame_all() {
  viewport_.rig_camera = -1;
  viewport_.orbit.frame(scene_bounds(scene_, true));
}

void Studio::delete_selection() {
  const auto selection = scene_.selection();
  if (selection.empty()) return;
  undo_.begin(selection.size() == 1 ? "Delete " + scene_.find(selection[0])->name
                                    : "Delete " + std::to_string(selection.size()) + " nodes");
  for (NodeId id : selection) scene_.remove(id);
  undo_.commit();
}

nlohmann::json Studio::studio_state() const {
  const OrbitCamera& o = viewport_.orbit;
  const GroomViewState& g = groom_;
  return {{"workspace", workspace_id(workspace_)},
          {"orbit",
           {{"target", {o.target.x(), o.target.y(), o.target.z()}},
            {"azimuth", o.azimuth},
            {"elevation", o.elevation},
            {"distance", o.distance}}},
          {"groom",
           {{"fibre_count", g.fibre_count},
            {"live", g.fibres_live},
            {"root_seed", g.root_seed},
            {"weighting", groom::fibre_weighting_name(g.binding.weighting)},
            {"neighbours", g.binding.neighbours},
            {"clump", g.fibres.clump},
            {"clump_profile", g.fibres.clump_profile},
            {"frizz", g.fibres.frizz},
            {"frizz_wavelength", g.fibres.frizz_wavelength},
            {"length_variation", g.fibres.length_variation},
            {"seed", g.fibres.seed}}}};
}

void Studio::apply_studio_state(const nlohmann::json& state) {
  try {
    Workspace w;
    if (state.contains("workspace") && parse_workspace(state["workspace"].get<std::string>(), &w))
      workspace_ = w;
    if (state.contains("orbit")) {
      const auto& o = state["orbit"];
      const auto t = o.at("target");
      OrbitCamera cam = viewport_.orbit;
      cam.target = {t.at(0).get<float>(), t.at(1).get<float>(), t.at(2).get<float>()};
      cam.azimuth = o.at("azimuth").get<float>();
      cam.elevation = o.at("elevation").get<float>();
      cam.distance = o.at("distance").get<float>();
      if (cam.target.allFinite() && std::isfinite(cam.azimuth) && std::isfinite(cam.elevation) &&
          std::isfinite(cam.distance) && cam.distance > 0)
        viewport_.orbit = cam;
    }
    if (state.contains("groom")) apply_groom_state(state["groom"]);
  } catch (const std::exception&) {
    post(Message::Warning, "the project's view state was unreadable; using the default view");
  }
}

void Studio::apply_groom_state(const nlohmann::json& j) {
  // Options are validated one by one so a project from a newer version keeps what it can.
  GroomViewState g = groom_;
  auto number = [&](const char* key, auto& out, double lo, double hi) {
    if (!j.contains(key) || !j[key].is_number()) return;
    const double v = j[key].get<double>();
    if (std::isfinite(v) && v >= lo && v <= hi)
      out = static_cast<std::remove_reference_t<decltype(out)>>(v);
  };
  number("fibre_count", g.fibre_count, 1, 4'000'000);
  number("root_seed", g.root_seed, 0, 1e18);
  number("neighbours", g.binding.neighbours, 1, 4);
  number("clump", g.fibres.clump, 0, 1);
  number("clump_profile", g.fibres.clump_profile, 1e-3, 100);
  number("frizz", g.fibres.frizz, 0, 1);
  number("frizz_wavelength", g.fibres.frizz_wavelength, 1e-4, 10);
  number("length_variation", g.fibres.length_variation, 0, 0.99);
  number("seed", g.fibres.seed, 0, 1e18);
  if (j.contains("live") && j["live"].is_boolean()) g.fibres_live = j["live"].get<bool>();
  if (j.contains("weighting") && j["weighting"].is_string())
    groom::parse_fibre_weighting(j["weighting"].get<std::string>(), &g.binding.weighting);
  groom_ = std::move(g);
}

void Studio::handle_shortcuts() {
  ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput || file_dialog_.open) return;
  const bool ctrl = io.KeyCtrl;
  if (ctrl && key_pressed(ImGui::GetKeyIndex(ImGuiKey_Z)))
    io.KeyShift ? undo_.redo() : undo_.undo();
  if (ctrl && key_pressed(ImGui::GetKeyIndex(ImGuiKey_Y))) undo_.redo();
  if (ctrl && key_pressed(keys_.n)) new_scene();
  if (ctrl && key_pressed(keys_.q)) request_quit();
  if (ctrl && key_pressed(keys_.o))
    open_file_dialog(file_dialog_, "Open project", false, kProjectExtension,
                     [this](const std::filesystem::path& p) { open_project(p); });
  if (ctrl && key_pressed(keys_.s)) {
    if (!project_path_.empty() && !io.KeyShift)
      save_project(project_path_);
    else
      open_file_dialog(file_dialog_, "Save project", true, kProjectExtension,
                       [this](const std::filesystem::path& p) { save_project(p); });
  }
  if (!ctrl && key_pressed(ImGui::GetKeyIndex(ImGuiKey_Delete))) delete_selection();
  if (ctrl && keys_.digit1 >= 0)
    for (int i = 0; i < kWorkspaceCount; ++i)
      if (key_pressed(keys_.digit1 + i)) workspace_ = kWorkspaces[i];
}

bool Studio::restore_autosave(std::string* error) {
  offer_restore_ = false;
  if (!autosave_) return false;
  if (!open_project_now(autosave_->recoverable_path(), error)) return false;
  project_path_.clear();
  undo_.mark_unsaved();
  return true;
}

void Studio::discard_autosave() {
  offer_restore_ = false;
  if (autosave_) autosave_->discard();
}

void Studio::draw_modals() {
  if (offer_restore_) {
    ImGui::OpenPopup("Restore unsaved work?");
    if (ImGui::BeginPopupModal("Restore unsaved work?", nullptr,
                               ImGuiWindowFlags_AlwaysAutoResize)) {
      ImGui::TextUnformatted("The studio did not shut down cleanly last time.");
      ImGui::TextUnformatted("Its unsaved work was autosaved. Restore it?");
      if (ImGui::Button("Restore", ImVec2(120, 0))) {
        std::string error;
        if (restore_autosave(&error))
          post(Message::Info, "Restored the autosaved work; save it to keep it");
        else
          post(Message::Error, "could not restore: " + error);
        ImGui::CloseCurrentPopup();
      }
      ImGui::SameLine();
      if (ImGui::Button("Discard", ImVec2(120, 0))) {
        discard_autosave();
        ImGui::CloseCurrentPopup();
      }
      ImGui::EndPopup();
    }
  }
  if (quit_pending_) {
    ImGui::OpenPopup("Quit with unsaved changes?");
    if (ImGui::BeginPopupModal("Quit with unsaved changes?", nullptr,
                               ImGuiWindowFlags_AlwaysAutoResize)) {
      ImGui::TextUnformatted("The scene has changes that are not saved.");
      if (ImGui::Button("Save", ImVec2(100, 0))) {
        quit_pending_ = false;
        ImGui::CloseCurrentPopup();
        if (project_path_.empty())
          open_file_dialog(file_dialog_, "Save project", true, kProjectExtension,
                           [this](const std::filesystem::path& p) { save_project(p); });
        else
          save_project(project_path_);
      }
      ImGui::SameLine();
      if (ImGui::Button("Quit without saving", ImVec2(160, 0))) {
        quit_pending_ = false;
        quit_confirmed_ = true;
        ImGui::CloseCurrentPopup();
      }
      ImGui::SameLine();
      if (ImGui::Button("Cancel", ImVec2(100, 0))) {
        quit_pending_ = false;
        ImGui::CloseCurrentPopup();
      }
      ImGui::EndPopup();
    }
  }
}

void Studio::build_ui() {
  StudioContext ctx = context();
  handle_shortcuts();
  const float menu_height = draw_main_menu(ctx);
  const StudioLayout layout = compute_layout(ImGui::GetIO().DisplaySize, menu_height);
  draw_workspace_bar(ctx, layout.workspace_bar);
  draw_outliner(ctx, layout.outliner);
  switch (workspace_) {
    case Workspace::Capture:
      draw_capture_view(ctx, layout.workspace_panel);
      break;
    case Workspace::Groom:
      draw_groom_view(ctx, layout.workspace_panel);
      break;
    case Workspace::Fit:
      draw_fit_view(ctx, layout.workspace_panel);
      break;
    case Workspace::Animate:
      draw_animate_view(ctx, layout.workspace_panel);
      break;
    case Workspace::Scan:
      draw_scan_view(ctx, layout.workspace_panel);
      break;
  }
  draw_viewport(ctx, layout.viewport);
  draw_inspector(ctx, layout.inspector);
  draw_status_bar(ctx, layout.status_bar);
  draw_file_dialog(ctx);
  draw_modals();
}

void Studio::render_viewport(int width, int height) {
  StudioContext ctx = context();
  const ViewCamera camera = current_view_camera(ctx, width, height);
  const bool animated = workspace_ == Workspace::Animate && animate_.display;
  engine_.render(animated ? *animate_.display : scene_, camera,
                 viewport_.settings[static_cast<int>(workspace_)]);
}

void Studio::tick(double now, bool user_active) {
  for (const JobOutcome& outcome : jobs_.poll()) {
    // A load that failed or was cancelled ran no completion: the studio is no longer loading.
    if (outcome.id == load_job_) busy_loading_ = false;
    if (outcome.id == compose_job_) capture_.composing = false;
    if (outcome.id == maps_job_) capture_.computing_maps = false;
    if (outcome.id == fibre_job_) groom_.regenerating = false;
    if (outcome.id == volume_job_) groom_.building_volume = false;
    if (outcome.id == bake_job_) animate_.baking = false;
    if (outcome.id == export_job_) animate_.exporting = false;
    if (outcome.id == train_job_) animate_.training = false;
    if (outcome.id == scan_job_) scan_.running = false;  // the scene keeps the last scan
    if (outcome.id == fit_job_ && fit_.running) {
      // Cancelled or failed: the strands stay at the last snapshot, as one undo step.
      fit_.running = false;
      fit_.preparing = false;
      if (fit_.run) finish_fit(*fit_.run);
    }
    if (outcome.cancelled)
      post(Message::Warning, outcome.name + ": cancelled");
    else if (!outcome.error.empty())
      post(Message::Error, outcome.name + ": " + outcome.error);
  }
  if (user_active) last_input_ = now;
  update_capture_picture();
  update_fibres();
  update_animation(now);
  update_fit_strands();
  if (!autosave_ || autosave_running_ || !undo_.dirty()) return;
  if (scene_.version() == autosaved_version_) return;
  if (now - last_input_ < settings_.autosave_idle_seconds) return;
  if (now - last_autosave_ < settings_.autosave_interval_seconds) return;
  autosave_running_ = true;
  last_autosave_ = now;
  auto snapshot = snapshot_of(scene_);
  const std::uint64_t version = scene_.version();
  const nlohmann::json state = studio_state();
  AutosaveStore* store = autosave_.get();
  jobs_.submit("Autosave", [this, snapshot, state, store, version](JobProgress&) -> JobCompletion {
    try {
      store->save(*snapshot, state);
    } catch (...) {
      autosave_running_ = false;
      throw;
    }
    return [this, version] {
      autosave_running_ = false;
      autosaved_version_ = version;
    };
  });
}

bool Studio::wants_continuous_frames() const {
  return !jobs_.idle() || busy_loading_ || capture_busy() || groom_busy() ||
         viewport_.camera_moving || offer_restore_ || quit_pending_ || animate_busy() ||
         fit_busy() || (animate_.playing && workspace_ == Workspace::Animate);
}

void Studio::shutdown(int window_width, int window_height) {
  jobs_.cancel_all();
  jobs_.wait_all();
  jobs_.poll();
  settings_.window_width = window_width;
  settings_.window_height = window_height;
  settings_.workspace = workspace_;
  for (int i = 0; i < kWorkspaceCount; ++i) settings_.view[i] = viewport_.settings[i];
  settings_.last_directory = file_dialog_.directory.string();
  try {
    save_settings(options_.config_dir, settings_);
  } catch (const std::exception& e) {
    // Settings are a convenience; failing to write them must not block quitting.
    std::fprintf(stderr, "strand-studio: %s\n", e.what());
  }
  if (autosave_) autosave_->end_session();
}

}  // namespace ss
