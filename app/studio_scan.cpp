// The Studio's Scan work: a time-of-flight capture (docs/scan-format.md) to one labelled mesh of
// body and hairstyle, as a job with progress and cancel; its views and mesh in the scene.
#include <cstdio>

#include "app/resources.hpp"
#include "app/studio.hpp"
#include "core/io/file_error.hpp"
#include "core/scan/tof_capture_io.hpp"
#include "panels/panels.hpp"

#include <nlohmann/json.hpp>

#include <fstream>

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
  std::ifstream in(file);
  if (!in) {
    *error = file.string() + ": missing (not a time-of-flight capture folder)";
    return false;
  }
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    const auto& list = j.at("views");
    *views = static_cast<int>(list.size());
    *frames = 0;
    if (j.contains("frames") && j["frames"].is_array() && !j["frames"].empty() &&
        j["frames"].front().is_number_integer())
      *frames = j["frames"].front().get<int>();
  } catch (const std::exception& e) {
    *error = file.string() + ": " + e.what();
    return false;
  }
  *truth = std::filesystem::exists(folder / "truth");
  return true;
}

}  // namespace

void Studio::open_scan_capture(const std::filesystem::path& folder) {
  std::string error;
  int views = 0, frames = 0;
  bool truth = false;
  if (!read_capture_outline(folder, &views, &frames, &truth, &error)) {
    post(Message::Error, "Scan: " + error);
    return;
  }
  scan_.folder = folder;
  scan_.views = views;
  scan_.frames = frames;
  scan_.has_truth = truth;
  workspace_ = Workspace::Scan;
  post(Message::Info, "Scan: " + std::to_string(views) + " views in " + folder.filename().string() +
                          (truth ? " (with truth)" : ""));
}

void Studio::start_scan() {
  if (scan_.running) return;
  if (scan_.folder.empty()) {
    post(Message::Warning, "Scan: open a time-of-flight capture first");
    return;
  }
  auto run = std::make_shared<ScanRun>();
  scan_.run = run;
  scan_.running = true;
  const std::filesystem::path folder = scan_.folder;
  scan::ScanOptions options = scan_.options;
  options.poisson_helper = poisson_helper_path();
  scan_job_ =
      jobs_.submit("Scan", [this, run, folder, options](JobProgress& progress) -> JobCompletion {
        progress.set_status("reading the capture");
        {
          std::lock_guard<std::mutex> lock(run->mutex);
          run->stage = "read";
          ++run->version;
        }
        const scan::TofCapture capture = scan::load_tof_capture(folder);
        if (progress.cancelled()) throw std::runtime_error("cancelled");
        // Stages and their share of the job, for the progress bar.
        static const std::pair<const char*, double> kShares[] = {
            {"average", 0.05}, {"register", 0.10}, {"refine", 0.50},
            {"poisson", 0.25}, {"evaluate", 0.03}, {"baseline", 0.07}};
        scan::ScanProgress p;
        p.cancel = progress.cancel_flag();
        p.on_progress = [&](const std::string& stage, double fraction) {
          double before = 0, share = 0;
          for (const auto& [name, s] : kShares) {
            if (stage == name) {
              share = s;
              break;
            }
            before += s;
          }
          progress.set_fraction(before + share * fraction);
          progress.set_status(stage);
          std::lock_guard<std::mutex> lock(run->mutex);
          run->stage = stage;
          run->stage_fraction = fraction;
          ++run->version;
        };
        p.on_iteration = [&](const std::vector<double>& eps) {
          std::lock_guard<std::mutex> lock(run->mutex);
          run->eps_cm.resize(1);
          run->eps_cm.insert(run->eps_cm.end(), eps.begin(), eps.end());
          ++run->version;
        };
        scan::ScanOptions o = options;
        std::shared_ptr<const scan::ScanResult> result;
        try {
          result = std::make_shared<const scan::ScanResult>(scan::run_scan(capture, o, &p));
        } catch (const scan::ScanCancelled&) {
          throw std::runtime_error("cancelled");
        } catch (const std::invalid_argument& e) {
          throw std::runtime_error(folder.filename().string() + ": " + e.what());
        }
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
          scan_.running = false;
          scan_.registered_meshes = *registered;
          scan_.refined_meshes = *refined;
          finish_scan(result);
        };
      });
}

void Studio::cancel_scan() {
  if (!scan_.running) return;
  jobs_.cancel(scan_job_);
}

void Studio::finish_scan(std::shared_ptr<const scan::ScanResult> result) {
  scan_.result = result;
  scan_.registered_places.clear();
  scan_.refined_places.clear();
  for (std::size_t v = 0; v < result->views.size(); ++v) {
    scan_.registered_places.push_back(place(result->common_to_output * result->initial_poses[v]));
    scan_.refined_places.push_back(place(result->common_to_output * result->final_poses[v]));
  }
  undo_.begin("Scan");
  if (scan_.group_node && scene_.contains(scan_.group_node)) scene_.remove(scan_.group_node);
  scan_.group_node = scene_.add("Scan", Payload());
  scan_.view_nodes.assign(result->views.size(), 0);
  const bool refined = scan_.show_refined;
  for (std::size_t v = 0; v < result->views.size(); ++v) {
    const auto& mesh = refined ? scan_.refined_meshes[v] : scan_.registered_meshes[v];
    if (!mesh) continue;
    char name[32];
    std::snprintf(name, sizeof name, "View %zu", v);
    scan_.view_nodes[v] =
        scene_.add(name, mesh, scan_.group_node,
                   refined ? scan_.refined_places[v] : scan_.registered_places[v]);
    scene_.set_visible(scan_.view_nodes[v], scan_.show_views);
  }
  scan_.mesh_node =
      scene_.add("Scan mesh", std::make_shared<const MeshData>(result->mesh), scan_.group_node);
  // The views and the mesh overlap: one of the two is shown.
  scene_.set_visible(scan_.mesh_node, !scan_.show_views);
  undo_.commit();
  scan_.shown_refined = refined;
  frame_all();
  const scan::ScanReport& r = result->report;
  char text[200];
  std::snprintf(text, sizeof text, "Scan: eps %.2f -> %.2f cm, %zu triangles", r.eps_before_cm,
                r.eps_after_cm, result->mesh.mesh.n_faces());
  post(Message::Info, text);
  for (const std::string& w : r.warnings) post(Message::Warning, "Scan: " + w);
}

void Studio::show_scan_refined(bool refined) {
  scan_.show_refined = refined;
  if (!scan_.result || refined == scan_.shown_refined) return;
  scan_.shown_refined = refined;
  // A view setting: the nodes show the other stage of the same scan, outside the undo history.
  undo_.untracked([&] {
    for (std::size_t v = 0; v < scan_.view_nodes.size(); ++v) {
      const NodeId id = scan_.view_nodes[v];
      if (!id || !scene_.contains(id)) continue;
      scene_.set_payload(id, refined ? scan_.refined_meshes[v] : scan_.registered_meshes[v]);
      scene_.set_transform(id, refined ? scan_.refined_places[v] : scan_.registered_places[v]);
    }
  });
}

void Studio::send_scan_to_groom() {
  if (!scan_.mesh_node || !scene_.contains(scan_.mesh_node)) {
    post(Message::Warning, "Scan: no scan mesh in the scene; run a scan first");
    return;
  }
  undo_.begin("Send scan to Groom");
  for (NodeId id : scene_.nodes_of_kind(NodeKind::Mesh))
    if (id != scan_.mesh_node && scene_.find(id)->visible) scene_.set_visible(id, false);
  scene_.set_visible(scan_.mesh_node, true);
  if (scan_.group_node && scene_.contains(scan_.group_node))
    scene_.set_visible(scan_.group_node, true);
  scene_.set_selected(scan_.mesh_node, true);
  undo_.commit();
  scan_.show_views = false;
  workspace_ = Workspace::Groom;
  post(Message::Info,
       "Groom: guides are drawn on the scan mesh; paint a scalp on it with the scalp brush to "
       "root them");
}

}  // namespace ss
