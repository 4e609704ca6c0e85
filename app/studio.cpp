#include "app/studio.hpp"

#include <imgui.h>

#include <cmath>
#include <stdexcept>

#include "app/workspace_registry.hpp"
#include "app/workspaces/capture_workspace.hpp"
#include "core/capture/capture_folder.hpp"
#include "core/capture/capture_scene.hpp"
#include "core/geom/surface_query.hpp"
#include "core/io/project_file.hpp"
#include "core/io/scene_export.hpp"
#include "core/io/scene_import.hpp"
#include "core/synthetic/demo_scene.hpp"
#include "panels/panels.hpp"
#include "render/scene_bounds.hpp"

namespace ss {

std::shared_ptr<Scene> snapshot_of(const Scene& scene) {
  auto copy = std::make_shared<Scene>(scene);
  copy->set_observer(nullptr);
  return copy;
}

Studio::Studio(RenderEngine& engine, StudioOptions options)
    : engine_(engine), options_(std::move(options)), jobs_(std::max(1u, options_.worker_threads)) {
  std::string warning;
  settings_ = load_settings(options_.config_dir, &warning);
  if (!warning.empty()) post(Message::Warning, warning);
  for (const WorkspaceEntry& entry : workspace_registry()) {
    modules_.push_back(entry.make(*this));
    module_list_.push_back(modules_.back().get());
  }
  workspace_ = settings_.workspace;
  for (int i = 0; i < kWorkspaceCount; ++i) viewport_.settings[i] = settings_.view[i];
  if (!settings_.last_directory.empty()) file_dialog_.directory = settings_.last_directory;
  viewport_.orbit.azimuth = 0.55f;
  viewport_.orbit.elevation = 0.12f;
  make_shortcuts();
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
  // Job bodies may use their module's members (the Animate export shares its follower lock):
  // they end before the modules do.
  jobs_.cancel_all();
  jobs_.wait_all();
}

WorkspaceModule& Studio::module(Workspace w) {
  for (WorkspaceModule* m : module_list_)
    if (m->info().id == w) return *m;
  throw std::logic_error("no module for a registered workspace");
}

StudioContext Studio::context() {
  return {scene_,    undo_,        jobs_,          engine_,
          *this,     workspace_,   module_list_,   module(workspace_),
          viewport_, file_dialog_, import_dialog_, messages_,
          keys_,     shortcuts_};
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
  for (WorkspaceModule* m : module_list_) m->on_scene_replaced();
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

bool Studio::open_capture_now(const std::filesystem::path& folder, std::string* error) {
  try {
    std::vector<std::string> problems;
    Scene scene = read_capture_scene(folder, problems, nullptr);
    install_capture(std::move(scene), folder, std::move(problems));
    return true;
  } catch (const std::exception& e) {
    if (error) *error = e.what();
    return false;
  }
}

void Studio::install_capture(Scene&& scene, const std::filesystem::path& folder,
                             std::vector<std::string> problems) {
  replace_scene(std::move(scene), {});
  module_of<CaptureWorkspace>().on_capture_opened(folder, std::move(problems));
}

void Studio::open_capture(const std::filesystem::path& folder) {
  if (busy_loading_) return;
  busy_loading_ = true;
  load_job_ = jobs_.submit(
      "Open capture " + folder.filename().string(),
      [this, folder](JobProgress& progress) -> JobCompletion {
        auto problems = std::make_shared<std::vector<std::string>>();
        auto scene = std::make_shared<Scene>(read_capture_scene(folder, *problems, &progress));
        return [this, scene, folder, problems] {
          busy_loading_ = false;
          install_capture(std::move(*scene), folder, std::move(*problems));
        };
      });
}

ImportOptions Studio::with_bind_candidates(ImportOptions options, NodeId bind_mesh) const {
  if (options.as != ImportKind::Guides) return options;
  for (const geom::SurfaceMesh& m : geom::scene_surfaces(scene_, false))
    if (bind_mesh == 0 || m.tag == bind_mesh) options.bind_to.push_back(m);
  return options;
}

void Studio::install_import(const ImportResult& r) {
  const bool was_empty = scene_.size() == 0;
  undo_.begin("Import " + r.name);
  NodeId id = 0;
  if (r.mesh)
    id = scene_.add(r.name, r.mesh);
  else if (r.strands)
    id = scene_.add(r.name, r.strands);
  else if (r.guides)
    id = scene_.add(r.name, r.guides);
  scene_.select_only(id);
  undo_.commit();
  if (was_empty) frame_all();
  post(Message::Info, "Imported " + r.summary);
  if (r.unbound_roots > 0)
    post(Message::Warning, r.name + ": " + std::to_string(r.unbound_roots) +
                               " guide roots are too far from the mesh and stay unbound");
}

bool Studio::import_now(const std::filesystem::path& path, const ImportOptions& options,
                        NodeId bind_mesh, std::string* error) {
  try {
    install_import(load_import(path, with_bind_candidates(options, bind_mesh)));
    return true;
  } catch (const std::exception& e) {
    if (error) *error = e.what();
    return false;
  }
}

void Studio::import_file(const std::filesystem::path& path, const ImportOptions& options,
                         NodeId bind_mesh) {
  const ImportOptions prepared = with_bind_candidates(options, bind_mesh);
  if (path.has_parent_path()) file_dialog_.directory = path.parent_path();
  jobs_.submit(
      "Import " + path.filename().string(),
      [this, path, prepared](JobProgress& progress) -> JobCompletion {
        auto result = std::make_shared<ImportResult>(load_import(path, prepared, &progress));
        return [this, result] {
          // The mesh the guides were bound to may have gone while the job ran.
          if (result->guides && result->guides->mesh && !scene_.contains(result->guides->mesh)) {
            post(Message::Error,
                 "Import " + result->name + ": the mesh to bind to was removed meanwhile");
            return;
          }
          install_import(*result);
        };
      });
}

void Studio::request_import(std::vector<std::filesystem::path> paths) {
  for (auto& p : paths) import_dialog_.waiting.push_back(std::move(p));
  preview_next_import();
}

void Studio::preview_next_import() {
  ImportDialogState& st = import_dialog_;
  if (st.open || st.inspecting || st.waiting.empty()) return;
  const std::filesystem::path path = st.waiting.front();
  st.waiting.pop_front();
  st.inspecting = true;
  inspect_job_ = jobs_.submit(
      "Read " + path.filename().string(), [this, path](JobProgress& progress) -> JobCompletion {
        progress.set_status("reading");
        auto preview = std::make_shared<ImportPreview>(inspect_import(path));
        return [this, preview] {
          import_dialog_.inspecting = false;
          import_dialog_.show(std::move(*preview));
        };
      });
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

void Studio::export_scene(const std::filesystem::path& path, const ExportPreset& preset) {
  auto snapshot = snapshot_of(scene_);
  file_dialog_.directory = path.parent_path();
  jobs_.submit("Export " + path.filename().string(),
               [this, snapshot, path, preset](JobProgress& progress) -> JobCompletion {
                 progress.set_status("writing");
                 SceneExportOptions options;
                 options.preset = preset;
                 const ExportSummary s = ss::export_scene(path, *snapshot, options);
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
  nlohmann::json workspaces = nlohmann::json::object();
  for (const WorkspaceModule* m : module_list_) workspaces[m->info().key] = m->save_state();
  return {{"workspace", workspace_id(workspace_)},
          {"orbit",
           {{"target", {o.target.x(), o.target.y(), o.target.z()}},
            {"azimuth", o.azimuth},
            {"elevation", o.elevation},
            {"distance", o.distance}}},
          {"workspaces", std::move(workspaces)}};
}

void Studio::apply_view_state(const nlohmann::json& state) {
  try {
    Workspace w;
    if (state.contains("workspace") && parse_workspace(state["workspace"].get<std::string>(), &w))
      workspace_ = w;
    if (!state.contains("orbit")) return;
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
  } catch (const std::exception&) {
    post(Message::Warning, "the project's view state was unreadable; using the default view");
  }
}

void Studio::apply_workspace_state(WorkspaceModule& module, const nlohmann::json* state) {
  module.reset_state();
  if (!state) return;  // saved before this workspace kept a state: its defaults
  try {
    module.load_state(*state);
  } catch (const std::exception& e) {
    module.reset_state();
    post(Message::Warning, std::string("the project's ") + module.info().name +
                               " settings were unreadable (" + e.what() + "); using the defaults");
  }
}

void Studio::apply_studio_state(const nlohmann::json& state) {
  if (!state.is_object()) {
    if (!state.is_null())
      post(Message::Warning, "the project's studio section was unreadable; using the defaults");
    for (WorkspaceModule* m : module_list_) apply_workspace_state(*m, nullptr);
    return;
  }
  apply_view_state(state);
  const nlohmann::json* saved = state.contains("workspaces") && state["workspaces"].is_object()
                                    ? &state["workspaces"]
                                    : nullptr;
  for (WorkspaceModule* m : module_list_) {
    const char* key = m->info().key;
    const nlohmann::json* own = saved && saved->contains(key) ? &(*saved)[key] : nullptr;
    // Projects written before the workspace modules kept the groom options at the top level.
    if (!saved && state.contains(key)) own = &state[key];
    apply_workspace_state(*m, own);
  }
}

void Studio::make_shortcuts() {
  const auto row = [](const char* id, Key key, bool ctrl, bool shift, const char* action,
                      std::function<void()> run, ShortcutScope scope = ShortcutScope::Window) {
    return Shortcut{id, key, ctrl, shift, scope, action, std::move(run), {}};
  };
  const auto view = [this](float azimuth, float elevation) {
    return [this, azimuth, elevation] {
      viewport_.rig_camera = -1;
      viewport_.orbit.azimuth = azimuth;
      viewport_.orbit.elevation = elevation;
    };
  };
  shortcuts_ = {
      row("new", Key::N, true, false, "New scene", [this] { new_scene(); }),
      row("open", Key::O, true, false, "Open a project", [this] { open_project_dialog(); }),
      row("save", Key::S, true, false, "Save the project", [this] { save_project_dialog(false); }),
      row("save-as", Key::S, true, true, "Save the project as",
          [this] { save_project_dialog(true); }),
      row("quit", Key::Q, true, false, "Quit", [this] { request_quit(); }),
      row("undo", Key::Z, true, false, "Undo", [this] { undo_.undo(); }),
      row("redo", Key::Z, true, true, "Redo", [this] { undo_.redo(); }),
      row("redo-y", Key::Y, true, false, "Redo", [this] { undo_.redo(); }),
      row("delete", Key::Delete, false, false, "Delete the selected nodes",
          [this] { delete_selection(); }),
      row(
          "frame-selection", Key::F, false, false, "Frame the selection",
          [this] { frame_selection(); }, ShortcutScope::Viewport),
      row(
          "frame-all", Key::Home, false, false, "Frame everything", [this] { frame_all(); },
          ShortcutScope::Viewport),
      row("view-front", Key::Keypad1, false, false, "Front view", view(0.f, 0.f),
          ShortcutScope::Viewport),
      row("view-right", Key::Keypad3, false, false, "Right view", view(1.5707963f, 0.f),
          ShortcutScope::Viewport),
      row(
          "view-top", Key::Keypad7, false, false, "Top view",
          [this] { viewport_.rig_camera = -1, viewport_.orbit.elevation = 1.55f; },
          ShortcutScope::Viewport),
      row("help", Key::F1, false, false, "Show or hide this help",
          [this] { viewport_.show_help = !viewport_.show_help; }),
  };
  // Ctrl+1.. switch workspaces in the registry's order.
  for (std::size_t i = 0; i < module_list_.size() && i < 5; ++i) {
    const WorkspaceInfo& info = module_list_[i]->info();
    shortcuts_.push_back(row("", static_cast<Key>(static_cast<int>(Key::Digit1) + i), true, false,
                             "", [this, w = info.id] { workspace_ = w; }));
    shortcuts_.back().id = std::string("workspace.") + info.key;
    shortcuts_.back().action = std::string(info.name) + " workspace";
  }
}

void Studio::open_project_dialog() {
  open_file_dialog(file_dialog_, "Open project", false, kProjectExtension,
                   [this](const std::filesystem::path& p) { open_project(p); });
}

void Studio::save_project_dialog(bool always_ask) {
  if (!project_path_.empty() && !always_ask)
    save_project(project_path_);
  else
    open_file_dialog(file_dialog_, "Save project", true, kProjectExtension,
                     [this](const std::filesystem::path& p) { save_project(p); });
}

bool Studio::dispatch_shortcut(const KeyEvent& event) {
  const Shortcut* s = match_shortcut({&module(workspace_).shortcuts(), &shortcuts_}, event);
  if (s) s->run();
  return s != nullptr;
}

void Studio::handle_shortcuts() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput || file_dialog_.open || import_dialog_.open) return;
  for (const KeyEvent& e : pressed_keys(keys_, viewport_.hovered)) dispatch_shortcut(e);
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
  draw_restore_modal();
  draw_quit_modal();
}

void Studio::draw_restore_modal() {
  if (!offer_restore_) return;
  {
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
}

void Studio::draw_quit_modal() {
  if (quit_pending_) {
    ImGui::OpenPopup("Quit with unsaved changes?");
    if (ImGui::BeginPopupModal("Quit with unsaved changes?", nullptr,
                               ImGuiWindowFlags_AlwaysAutoResize)) {
      ImGui::TextUnformatted("The scene has changes that are not saved.");
      if (ImGui::Button("Save", ImVec2(100, 0))) {
        quit_pending_ = false;
        ImGui::CloseCurrentPopup();
        save_project_dialog(false);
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

void Studio::set_ui_scale(float scale) {
  settings_.ui_scale = std::clamp(std::isfinite(scale) ? scale : 1.f, 0.5f, 3.f);
}

void Studio::apply_ui_scale() {
  if (!base_style_) base_style_ = ImGui::GetStyle();
  if (applied_ui_scale_ == settings_.ui_scale) return;
  applied_ui_scale_ = settings_.ui_scale;
  ImGui::GetStyle() = *base_style_;
  ImGui::GetStyle().ScaleAllSizes(applied_ui_scale_);
  ImGui::GetIO().FontGlobalScale = applied_ui_scale_;
}

void Studio::build_ui() {
  apply_ui_scale();
  StudioContext ctx = context();
  const float menu_height = draw_main_menu(ctx);
  const StudioLayout layout =
      compute_layout(ImGui::GetIO().DisplaySize, menu_height, settings_.panels, settings_.ui_scale);
  draw_workspace_bar(ctx, layout.workspace_bar);
  draw_outliner(ctx, layout.outliner);
  ctx.active.draw_panel(layout.workspace_panel);
  draw_viewport(ctx, layout.viewport);
  draw_inspector(ctx, layout.inspector);
  draw_status_bar(ctx, layout.status_bar);
  drag_panel_borders(layout, settings_.panels, settings_.ui_scale);
  draw_file_dialog(file_dialog_);
  draw_import_dialog(ctx);
  draw_modals();
  // After the viewport has said whether the mouse is over it.
  handle_shortcuts();
}

void Studio::render_viewport(int width, int height) {
  const ViewCamera camera = current_view_camera(scene_, viewport_, width, height);
  WorkspaceModule& active = module(workspace_);
  ViewSettings settings = viewport_.settings[static_cast<int>(workspace_)];
  active.adjust_view_settings(settings);
  const Scene* shown = active.display_scene();
  engine_.render(shown ? *shown : scene_, camera, settings);
}

void Studio::tick(double now, bool user_active) {
  for (const JobOutcome& outcome : jobs_.poll()) {
    // A load that failed or was cancelled ran no completion: the studio is no longer loading.
    if (outcome.id == load_job_) busy_loading_ = false;
    if (outcome.id == inspect_job_) import_dialog_.inspecting = false;
    for (WorkspaceModule* m : module_list_) m->on_job_finished(outcome);
    if (outcome.cancelled)
      post(Message::Warning, outcome.name + ": cancelled");
    else if (!outcome.error.empty())
      post(Message::Error, outcome.name + ": " + outcome.error);
  }
  preview_next_import();
  if (user_active) last_input_ = now;
  for (WorkspaceModule* m : module_list_) m->tick(now, m->info().id == workspace_);
  autosave_if_idle(now);
}

void Studio::autosave_if_idle(double now) {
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

bool Studio::workspaces_busy() const {
  for (const WorkspaceModule* m : module_list_)
    if (m->busy()) return true;
  return false;
}

bool Studio::wants_continuous_frames() const {
  return !jobs_.idle() || busy_loading_ || workspaces_busy() || viewport_.camera_moving ||
         offer_restore_ || quit_pending_;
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
  if (!autosave_) return;
  if (keep_autosave_on_exit_)
    autosave_->end_session_keeping_work();
  else
    autosave_->end_session();
}

std::string Studio::quit_on_signal(const char* signal_name) {
  quit_confirmed_ = true;
  // Jobs under way stop (an autosave keeps the previous file; the one below is the newest);
  // results already computed, an import say, are installed first so that they are kept too.
  jobs_.cancel_all();
  jobs_.wait_all();
  jobs_.poll();
  const std::string why = std::string("stopped by ") + signal_name;
  if (!undo_.dirty() || scene_.size() == 0) return why + "; nothing unsaved";
  if (!autosave_) return why + "; unsaved changes are lost (autosave is off)";
  try {
    autosave_->save(scene_, studio_state());
  } catch (const std::exception& e) {
    return why + "; unsaved changes could not be autosaved: " + e.what();
  }
  keep_autosave_on_exit_ = true;
  return why + "; unsaved changes autosaved to " + autosave_->autosave_path().string() +
         ", offered for restore on the next start";
}

}  // namespace ss
