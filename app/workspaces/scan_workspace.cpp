#include "app/workspaces/scan_workspace.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>

#include "app/resources.hpp"
#include "core/io/file_error.hpp"
#include "core/io/json_error.hpp"
#include "core/scan/scan_job.hpp"
#include "core/scan/tof_capture_io.hpp"

namespace ss {

namespace {

// Distinct hues for the views of a scan, repeated beyond eight.
std::array<float, 3> view_color(std::size_t v) {
  static const std::array<float, 3> palette[] = {
      {0.90f, 0.45f, 0.35f}, {0.40f, 0.70f, 0.90f}, {0.55f, 0.80f, 0.40f}, {0.95f, 0.75f, 0.30f},
      {0.70f, 0.50f, 0.90f}, {0.35f, 0.80f, 0.75f}, {0.90f, 0.55f, 0.75f}, {0.75f, 0.75f, 0.45f}};
  return palette[v % std::size(palette)];
}

// A view's average mesh as a scene mesh in its camera frame, hair labelled. Triangles OpenMesh
// cannot add (two grid quads touching at one corner only) are left out.
std::shared_ptr<const MeshData> view_mesh_data(const scan::ViewMesh& view, std::size_t index) {
  auto d = std::make_shared<MeshData>();
  for (const Eigen::Vector3f& p : view.points) d->mesh.add_vertex({p.x(), p.y(), p.z()});
  for (const auto& t : view.triangles)
    d->mesh.add_face(OpenMesh::VertexHandle(t[0]), OpenMesh::VertexHandle(t[1]),
                     OpenMesh::VertexHandle(t[2]));
  d->labels.resize(view.points.size());
  for (std::size_t i = 0; i < view.points.size(); ++i)
    d->labels[i] = static_cast<std::uint8_t>(
        !view.hair.empty() && view.hair[i] ? RegionLabel::Hair : RegionLabel::Body);
  d->display_color = view_color(index);
  d->update_normals();
  return d;
}

Transform place(const Eigen::Isometry3d& camera_to_output) {
  Transform t;
  t.translation = camera_to_output.translation().cast<float>();
  t.rotation = Eigen::Quaternionf(camera_to_output.linear().cast<float>()).normalized();
  return t;
}

// Views and frames named by capture.json, without reading the frames.
bool read_capture_outline(const std::filesystem::path& folder, int* views, int* frames, bool* truth,
                          std::string* error) {
  const auto file = folder / "capture.json";
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    *error = file.string() + ": missing (not a time-of-flight capture folder)";
    return false;
  }
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    const nlohmann::json j = parse_json_text(file, text);
    if (!j.is_object() || !j.contains("views") || !j["views"].is_array()) {
      *error = file.string() + ": no \"views\" list";
      return false;
    }
    *views = static_cast<int>(j["views"].size());
    *frames = 0;
    if (j.contains("frames") && j["frames"].is_array() && !j["frames"].empty() &&
        j["frames"].front().is_number_integer())
      *frames = j["frames"].front().get<int>();
  } catch (const FileError& e) {
    *error = e.what();
    return false;
  }
  *truth = std::filesystem::exists(folder / "truth");
  return true;
}

}  // namespace

ViewSettings ScanWorkspace::view_defaults() {
  ViewSettings s;
  s.show_cameras = false;
  s.show_guides = false;
  return s;
}

ScanWorkspace::ScanWorkspace(WorkspaceHost& host) : host_(host) {}

void ScanWorkspace::on_scene_replaced() {
  // A new scene restarts node ids: every id of the old scan would name an unrelated node.
  if (state_.running) host_.jobs().cancel(scan_job_);
  state_.running = false;
  state_.run.reset();
  state_.result.reset();
  state_.registered_meshes.clear();
  state_.refined_meshes.clear();
  state_.registered_places.clear();
  state_.refined_places.clear();
  state_.group_node = 0;
  state_.view_nodes.clear();
  state_.mesh_node = 0;
  state_.shown_refined = state_.show_refined;
}

std::vector<NodeId> ScanWorkspace::referenced_nodes() const {
  std::vector<NodeId> ids;
  for (NodeId id : state_.view_nodes)
    if (id) ids.push_back(id);
  for (NodeId id : {state_.group_node, state_.mesh_node})
    if (id) ids.push_back(id);
  return ids;
}

void ScanWorkspace::on_job_finished(const JobOutcome& outcome) {
  if (outcome.id == scan_job_) state_.running = false;  // the scene keeps the last scan
}

void ScanWorkspace::draw_panel(const Rect& rect) {
  ScanPanelContext ctx{host_.scene(),       host_.undo(), host_.viewport(),
                       host_.file_dialog(), state_,       *this};
  draw_scan_view(ctx, rect);
}

nlohmann::json ScanWorkspace::save_state() const {
  return {{"version", 1},
          {"folder", state_.folder.string()},
          {"iterations", state_.options.max_refine_iterations},
          {"poisson_depth", state_.options.poisson_depth},
          {"show_refined", state_.show_refined},
          {"show_views", state_.show_views}};
}

void ScanWorkspace::load_state(const nlohmann::json& j) {
  if (j.value("version", 0) != 1) throw std::runtime_error("unknown version");
  const int iterations = j.at("iterations").get<int>();
  const int depth = j.at("poisson_depth").get<int>();
  if (iterations < 0 || iterations > 50 || depth < 5 || depth > 10)
    throw std::runtime_error("options out of range");
  const std::filesystem::path folder = j.at("folder").get<std::string>();
  state_.options.max_refine_iterations = iterations;
  state_.options.poisson_depth = depth;
  state_.show_refined = j.at("show_refined").get<bool>();
  state_.show_views = j.at("show_views").get<bool>();
  state_.folder.clear();
  // The capture's outline is read again; a folder that is gone is reported, not fatal.
  if (!folder.empty() && std::filesystem::exists(folder / "capture.json")) {
    std::string error;
    bool truth = false;
    if (read_capture_outline(folder, &state_.views, &state_.frames, &truth, &error)) {
      state_.folder = folder;
      state_.has_truth = truth;
    }
  }
}

void ScanWorkspace::reset_state() {
  const ScanViewState defaults;
  state_.folder.clear();
  state_.options = defaults.options;
  state_.show_refined = defaults.show_refined;
  state_.show_views = defaults.show_views;
}

void ScanWorkspace::open_scan_capture(const std::filesystem::path& folder) {
  std::string error;
  int views = 0, frames = 0;
  bool truth = false;
  if (!read_capture_outline(folder, &views, &frames, &truth, &error)) {
    post(Message::Error, "Scan: " + error);
    return;
  }
  state_.folder = folder;
  state_.views = views;
  state_.frames = frames;
  state_.has_truth = truth;
  host_.set_workspace(Workspace::Scan);
  post(Message::Info, "Scan: " + std::to_string(views) + " views in " + folder.filename().string() +
                          (truth ? " (with truth)" : ""));
}

void ScanWorkspace::start_scan() {
  if (state_.running) return;
  if (state_.folder.empty()) {
    post(Message::Warning, "Scan: open a time-of-flight capture first");
    return;
  }
  auto run = std::make_shared<ScanRun>();
  state_.run = run;
  state_.running = true;
  const std::filesystem::path folder = state_.folder;
  scan::ScanOptions options = state_.options;
  options.poisson_helper = poisson_helper_path();
  scan_job_ = host_.jobs().submit(
      "Scan", [this, run, folder, options](JobProgress& progress) -> JobCompletion {
        const auto show = [&run](const std::string& stage, double fraction) {
          std::lock_guard<std::mutex> lock(run->mutex);
          run->stage = stage;
          run->stage_fraction = fraction;
          ++run->version;
        };
        show("read", 0.0);
        // The same job as `strand-studio scan`; the events feed the panel's live view.
        scan::ScanJobEvents events;
        events.on_stage = show;
        events.on_iteration = [&run](const std::vector<double>& eps) {
          std::lock_guard<std::mutex> lock(run->mutex);
          run->eps_cm.resize(1);
          run->eps_cm.insert(run->eps_cm.end(), eps.begin(), eps.end());
          ++run->version;
        };
        const auto result = std::make_shared<const scan::ScanResult>(
            scan::run_scan_job({folder, options}, &progress, events));
        // The meshes the scene will show, built here off the UI thread.
        auto registered = std::make_shared<std::vector<std::shared_ptr<const MeshData>>>();
        auto refined = std::make_shared<std::vector<std::shared_ptr<const MeshData>>>();
        for (std::size_t v = 0; v < result->views.size(); ++v) {
          const bool used = result->registered[v] != 0;
          registered->push_back(used ? view_mesh_data(result->views[v], v) : nullptr);
          refined->push_back(used ? view_mesh_data(result->refined[v], v) : nullptr);
        }
        {
          std::lock_guard<std::mutex> lock(run->mutex);
          run->result = result;
          run->eps_cm = {result->report.eps_before_cm};
          run->eps_cm.insert(run->eps_cm.end(), result->report.eps_per_iteration_cm.begin(),
                             result->report.eps_per_iteration_cm.end());
          run->stage = "done";
          ++run->version;
        }
        return [this, result, registered, refined] {
          state_.running = false;
          state_.registered_meshes = *registered;
          state_.refined_meshes = *refined;
          finish_scan(result);
        };
      });
}

void ScanWorkspace::cancel_scan() {
  if (!state_.running) return;
  host_.jobs().cancel(scan_job_);
}

void ScanWorkspace::finish_scan(std::shared_ptr<const scan::ScanResult> result) {
  state_.result = result;
  state_.registered_places.clear();
  state_.refined_places.clear();
  for (std::size_t v = 0; v < result->views.size(); ++v) {
    state_.registered_places.push_back(place(result->common_to_output * result->initial_poses[v]));
    state_.refined_places.push_back(place(result->common_to_output * result->final_poses[v]));
  }
  host_.undo().begin("Scan");
  if (state_.group_node && host_.scene().contains(state_.group_node))
    host_.scene().remove(state_.group_node);
  state_.group_node = host_.scene().add("Scan", Payload());
  state_.view_nodes.assign(result->views.size(), 0);
  const bool refined = state_.show_refined;
  for (std::size_t v = 0; v < result->views.size(); ++v) {
    const auto& mesh = refined ? state_.refined_meshes[v] : state_.registered_meshes[v];
    if (!mesh) continue;
    char name[32];
    std::snprintf(name, sizeof name, "View %zu", v);
    state_.view_nodes[v] =
        host_.scene().add(name, mesh, state_.group_node,
                          refined ? state_.refined_places[v] : state_.registered_places[v]);
    host_.scene().set_visible(state_.view_nodes[v], state_.show_views);
  }
  state_.mesh_node = host_.scene().add("Scan mesh", std::make_shared<const MeshData>(result->mesh),
                                       state_.group_node);
  // The views and the mesh overlap: one of the two is shown.
  host_.scene().set_visible(state_.mesh_node, !state_.show_views);
  host_.undo().commit();
  state_.shown_refined = refined;
  host_.frame_all();
  const scan::ScanReport& r = result->report;
  char text[200];
  std::snprintf(text, sizeof text, "Scan: eps %.2f -> %.2f cm, %zu triangles", r.eps_before_cm,
                r.eps_after_cm, result->mesh.mesh.n_faces());
  post(Message::Info, text);
  for (const std::string& w : r.warnings) post(Message::Warning, "Scan: " + w);
}

void ScanWorkspace::show_scan_refined(bool refined) {
  state_.show_refined = refined;
  if (!state_.result || refined == state_.shown_refined) return;
  state_.shown_refined = refined;
  // A view setting: the nodes show the other stage of the same scan, outside the undo history.
  host_.undo().untracked([&] {
    for (std::size_t v = 0; v < state_.view_nodes.size(); ++v) {
      const NodeId id = state_.view_nodes[v];
      if (!id || !host_.scene().contains(id)) continue;
      host_.scene().set_payload(id,
                                refined ? state_.refined_meshes[v] : state_.registered_meshes[v]);
      host_.scene().set_transform(id,
                                  refined ? state_.refined_places[v] : state_.registered_places[v]);
    }
  });
}

void ScanWorkspace::send_scan_to_groom() {
  if (!state_.mesh_node || !host_.scene().contains(state_.mesh_node)) {
    post(Message::Warning, "Scan: no scan mesh in the scene; run a scan first");
    return;
  }
  host_.undo().begin("Send scan to Groom");
  for (NodeId id : host_.scene().nodes_of_kind(NodeKind::Mesh))
    if (id != state_.mesh_node && host_.scene().find(id)->visible)
      host_.scene().set_visible(id, false);
  host_.scene().set_visible(state_.mesh_node, true);
  if (state_.group_node && host_.scene().contains(state_.group_node))
    host_.scene().set_visible(state_.group_node, true);
  host_.scene().set_selected(state_.mesh_node, true);
  host_.undo().commit();
  state_.show_views = false;
  host_.set_workspace(Workspace::Groom);
  post(Message::Info,
       "Groom: guides are drawn on the scan mesh; paint a scalp on it with the scalp brush to "
       "root them");
}

}  // namespace ss
