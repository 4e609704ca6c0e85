#include "app/workspaces/capture_workspace.hpp"

#include "app/workspaces/fit_workspace.hpp"

#include <cmath>
#include <numbers>

#include "core/capture/capture_folder.hpp"
#include "core/capture/capture_scene.hpp"
#include "core/capture/undistort.hpp"
#include "core/io/file_error.hpp"
#include "core/io/image_file.hpp"
#include "core/orientation/orientation_error.hpp"
#include "core/orientation/orientation_job.hpp"
#include "core/orientation/orientation_map.hpp"
#include "core/synthetic/capture_render.hpp"

namespace ss {

namespace {

// The scene's visible strands in world coordinates, merged into one set.
std::shared_ptr<const StrandSetData> visible_strands(const Scene& scene) {
  std::vector<std::pair<std::shared_ptr<const StrandSetData>, Eigen::Matrix4f>> sets;
  for (NodeId id : scene.order()) {
    const Node& node = *scene.find(id);
    if (node.kind != NodeKind::StrandSet || !node.visible) continue;
    if (auto s = node.as<StrandSetData>(); s && s->strand_count() > 0)
      sets.emplace_back(s, scene.world_matrix(id));
  }
  if (sets.empty()) return nullptr;
  if (sets.size() == 1 && sets[0].second.isIdentity()) return sets[0].first;
  auto merged = std::make_shared<StrandSetData>();
  std::size_t points = 0;
  for (const auto& [s, m] : sets) points += s->point_count();
  merged->positions.resize(static_cast<Eigen::Index>(points), 3);
  merged->offsets = {0};
  Eigen::Index row = 0;
  for (const auto& [s, m] : sets) {
    for (Eigen::Index i = 0; i < s->positions.rows(); ++i, ++row)
      merged->positions.row(row) =
          (m * s->positions.row(i).transpose().homogeneous()).head<3>().transpose();
    for (std::size_t k = 1; k < s->offsets.size(); ++k)
      merged->offsets.push_back(static_cast<std::uint32_t>(row - s->point_count()) + s->offsets[k]);
  }
  return merged;
}

// The first visible mesh in world coordinates: what hides strands and draws the silhouette.
std::shared_ptr<const MeshData> visible_mesh(const Scene& scene) {
  for (NodeId id : scene.order()) {
    const Node& node = *scene.find(id);
    if (node.kind != NodeKind::Mesh || !node.visible) continue;
    auto mesh = node.as<MeshData>();
    if (!mesh) continue;
    const Eigen::Matrix4f m = scene.world_matrix(id);
    if (m.isIdentity()) return mesh;
    auto moved = std::make_shared<MeshData>(*mesh);
    for (auto v : moved->mesh.vertices()) {
      const auto p = moved->mesh.point(v);
      const Eigen::Vector3f q = (m * Eigen::Vector4f(p[0], p[1], p[2], 1.f)).head<3>();
      moved->mesh.set_point(v, TriMesh::Point(q.x(), q.y(), q.z()));
    }
    moved->update_normals();
    return moved;
  }
  return nullptr;
}

Image8 to_image8(const RgbImage& rgb) {
  Image8 out{rgb.width, rgb.height, 3, std::vector<std::uint8_t>(rgb.pixels.size())};
  for (std::size_t i = 0; i < rgb.pixels.size(); ++i)
    out.pixels[i] = static_cast<std::uint8_t>(std::lround(std::clamp(rgb.pixels[i], 0.f, 255.f)));
  return out;
}

}  // namespace

ViewSettings CaptureWorkspace::view_defaults() {
  ViewSettings s;
  s.show_cameras = true;
  s.show_guides = false;
  return s;
}

CaptureWorkspace::CaptureWorkspace(WorkspaceHost& host) : host_(host) {
  const auto fit_picture = [this] { state_.zoom = 0.f, state_.centre = {-1.f, -1.f}; };
  shortcuts_ = {
      {"capture.fit-picture", Key::F, false, false, ShortcutScope::Viewport,
       "Fit the camera picture to the viewport", fit_picture, [this] { return state_.image_view; }},
  };
}

void CaptureWorkspace::on_scene_replaced() {
  // Jobs were cancelled with the old scene; their completions never run.
  state_.picture.reset();
  state_.composing = state_.computing_maps = false;
  state_.camera = 0;
  state_.folder.clear();
  state_.problems.clear();
  requested_key_ = 0;
}

void CaptureWorkspace::on_capture_opened(const std::filesystem::path& folder,
                                         std::vector<std::string> problems) {
  state_.folder = folder;
  state_.problems = std::move(problems);
  host_.set_workspace(Workspace::Capture);
  const std::string opened = "Opened capture " + folder.filename().string();
  if (state_.problems.empty()) {
    post(Message::Info, opened);
    return;
  }
  // The status bar shows the first problem itself, so a layer left out is never silent.
  const std::size_t more = state_.problems.size() - 1;
  post(Message::Warning,
       opened + ": " + state_.problems.front() +
           (more ? " (and " + std::to_string(more) + " more, listed in the Capture panel)"
                 : std::string()));
}

void CaptureWorkspace::on_job_finished(const JobOutcome& outcome) {
  if (outcome.id == compose_job_) state_.composing = false;
  if (outcome.id == maps_job_) state_.computing_maps = false;
}

void CaptureWorkspace::tick(double, bool active) {
  if (active) update_capture_picture();
}

void CaptureWorkspace::adjust_view_settings(ViewSettings& settings) const {
  settings.highlight_camera = state_.camera;
}

CapturePanelContext CaptureWorkspace::panel_context() {
  return {host_.scene(), host_.engine(), host_.viewport(), host_.file_dialog(), state_, *this};
}

void CaptureWorkspace::draw_panel(const Rect& rect) {
  CapturePanelContext ctx = panel_context();
  draw_capture_view(ctx, rect);
}

void CaptureWorkspace::draw_viewport_replacement(const Rect& rect) {
  CapturePanelContext ctx = panel_context();
  draw_camera_image(ctx, rect);
}

nlohmann::json CaptureWorkspace::save_state() const {
  const CaptureLayerToggles& t = state_.toggles;
  return {{"version", 1},
          {"folder", state_.folder.string()},
          {"camera", state_.camera},
          {"image_view", state_.image_view},
          {"layers",
           {{"photo", t.photo},
            {"hair_mask", t.hair_mask},
            {"orientation", t.orientation},
            {"variance", t.variance},
            {"strands", t.strands},
            {"silhouette", t.silhouette},
            {"error", t.error},
            {"opacity", t.opacity}}}};
}

void CaptureWorkspace::load_state(const nlohmann::json& j) {
  if (j.value("version", 0) != 1) throw std::runtime_error("unknown version");
  CaptureViewState s;
  s.folder = j.at("folder").get<std::string>();
  s.camera = std::max(0, j.at("camera").get<int>());
  s.image_view = j.at("image_view").get<bool>();
  const auto& l = j.at("layers");
  CaptureLayerToggles& t = s.toggles;
  t.photo = l.at("photo").get<bool>();
  t.hair_mask = l.at("hair_mask").get<bool>();
  t.orientation = l.at("orientation").get<bool>();
  t.variance = l.at("variance").get<bool>();
  t.strands = l.at("strands").get<bool>();
  t.silhouette = l.at("silhouette").get<bool>();
  t.error = l.at("error").get<bool>();
  t.opacity = std::clamp(l.value("opacity", 0.7f), 0.f, 1.f);
  state_.folder = s.folder;
  state_.camera = s.camera;
  state_.image_view = s.image_view;
  state_.toggles = t;
}

void CaptureWorkspace::reset_state() {
  state_.image_view = false;
  state_.camera = 0;
  state_.toggles = CaptureLayerToggles{};
}

void CaptureWorkspace::find_head() {
  // One implementation: the Fit workspace's, which also makes the head the one it fits on.
  FitWorkspace& fit = host_.module_of<FitWorkspace>();
  fit.state().head_node = 0;
  fit.find_head();
}

void CaptureWorkspace::compute_orientation_maps() {
  if (state_.computing_maps) return;
  const Node* rig_node = host_.scene().first_of_kind(NodeKind::CameraRig);
  auto rig = rig_node ? rig_node->as<CameraRigData>() : nullptr;
  if (!rig) {
    post(Message::Warning, "no camera rig: open a capture folder first");
    return;
  }
  const NodeId rig_id = rig_node->id;
  std::vector<std::shared_ptr<const ImageLayerData>> masks;
  for (int i = 0; i < static_cast<int>(rig->cameras.size()); ++i)
    masks.push_back(find_camera_layers(host_.scene(), rig_id, i).hair_mask);
  state_.computing_maps = true;
  maps_job_ = host_.jobs().submit(
      "Orientation maps", [this, rig, rig_id, masks](JobProgress& progress) -> JobCompletion {
        // The same job as `strand-studio orient`, on the rig's photos (undistorted first).
        std::vector<int> camera_of;
        const std::vector<OrientationPhoto> photos =
            rig_orientation_photos(*rig, masks, &camera_of);
        const std::vector<OrientationPhotoResult> maps =
            run_orientation_job(photos, OrientationJobOptions{}, &progress);
        auto layers = std::make_shared<std::vector<ImageLayerData>>();
        auto problems = std::make_shared<std::vector<std::string>>();
        for (std::size_t k = 0; k < maps.size(); ++k) {
          if (!maps[k].error.empty()) {
            problems->push_back(maps[k].error);
            continue;
          }
          auto [bins, variance] =
              orientation_layers(maps[k].map, camera_of[k], photos[k].image.string());
          layers->push_back(std::move(bins));
          layers->push_back(std::move(variance));
        }
        return [this, rig_id, layers, problems] {
          state_.computing_maps = false;
          for (const std::string& p : *problems) post(Message::Error, p);
          if (!host_.scene().contains(rig_id) || layers->empty()) return;
          host_.undo().begin("Compute orientation maps");
          for (ImageLayerData& layer : *layers)
            set_camera_layer(host_.scene(), rig_id, std::move(layer));
          host_.undo().commit();
          post(Message::Info,
               "Computed " + std::to_string(layers->size() / 2) + " orientation maps");
        };
      });
}

void CaptureWorkspace::update_capture_picture() {
  if (!state_.image_view || state_.composing) return;
  const std::uint64_t key = capture_picture_key(host_.scene(), state_);
  if (key == 0 || key == requested_key_) return;
  NodeId rig_id = 0;
  const Camera* camera_ptr = capture_camera(host_.scene(), state_.camera, &rig_id);
  if (!camera_ptr) return;
  requested_key_ = key;
  state_.composing = true;
  const Camera camera = *camera_ptr;
  const int camera_index = state_.camera;
  const CameraLayers layers = find_camera_layers(host_.scene(), rig_id, camera_index);
  const CaptureLayerToggles toggles = state_.toggles;
  const bool project = toggles.strands || toggles.error || toggles.silhouette;
  auto strands = project ? visible_strands(host_.scene()) : nullptr;
  auto mesh = project ? visible_mesh(host_.scene()) : nullptr;
  auto previous = state_.picture;
  compose_job_ = host_.jobs().submit(
      "Camera picture",
      [this, key, camera, camera_index, layers, toggles, strands, mesh,
       previous](JobProgress& progress) -> JobCompletion {
        auto result = std::make_shared<CapturePicture>();
        result->key = key;
        result->camera = camera_index;
        result->photo_path = camera.image_path;
        if (previous && previous->photo && previous->photo_path == camera.image_path) {
          result->photo = previous->photo;
        } else if (!camera.image_path.empty()) {
          try {
            auto photo = std::make_shared<Image8>(to_image8(read_rgb_image(camera.image_path)));
            if (has_distortion(camera) && photo->width == camera.width &&
                photo->height == camera.height)
              *photo = undistort_image(camera, *photo);
            if (photo->width != camera.width || photo->height != camera.height)
              result->problem = camera.image_path + ": is " + std::to_string(photo->width) + "x" +
                                std::to_string(photo->height) + ", not the camera's " +
                                std::to_string(camera.width) + "x" + std::to_string(camera.height);
            else
              result->photo = photo;
          } catch (const std::exception& e) {
            result->problem = e.what();
          }
        }
        if (progress.cancelled()) throw std::runtime_error("cancelled");
        if ((toggles.strands || toggles.error) && strands) {
          progress.set_status("projecting strands");
          synthetic::CaptureRenderOptions options;
          options.samples = 2;
          // The photograph and planes are undistorted: project through the ideal pinhole.
          auto pass = synthetic::render_strand_directions(undistorted_camera(camera), mesh.get(),
                                                          *strands, options);
          result->strand_angle = std::move(pass.direction);
          result->mesh_coverage = std::move(pass.body_mask);
        } else if (toggles.silhouette && mesh) {
          auto pass = synthetic::render_strand_directions(undistorted_camera(camera), mesh.get(),
                                                          StrandSetData{}, {});
          result->mesh_coverage = std::move(pass.body_mask);
        }
        if (!result->strand_angle.empty() && layers.orientation) {
          const std::size_t n = result->strand_angle.size();
          std::vector<std::uint8_t> bins(n), mask;
          for (std::size_t i = 0; i < n && i < layers.orientation->pixels.size(); ++i)
            bins[i] = static_cast<std::uint8_t>(
                std::lround(layers.orientation->pixels[i] * 180.f / std::numbers::pi_v<float>) %
                180);
          if (layers.hair_mask) {
            mask.resize(n);
            for (std::size_t i = 0; i < n && i < layers.hair_mask->pixels.size(); ++i)
              mask[i] = layers.hair_mask->pixels[i] > 0.5f ? 255 : 0;
          }
          const OrientationError e =
              orientation_error(result->strand_angle, bins, camera.width, camera.height, mask);
          result->orientation_error = e.error;
          result->error_pixels = e.count;
          result->mean_error_degrees = e.mean * 180.0 / std::numbers::pi;
        }
        CaptureViewPlanes planes;
        planes.width = camera.width;
        planes.height = camera.height;
        planes.photo = result->photo.get();
        planes.hair_mask = layers.hair_mask.get();
        planes.orientation = layers.orientation.get();
        planes.variance = layers.variance.get();
        if (!result->strand_angle.empty()) planes.strand_angle = &result->strand_angle;
        if (!result->mesh_coverage.empty()) planes.mesh_coverage = &result->mesh_coverage;
        if (!result->orientation_error.empty())
          planes.orientation_error = &result->orientation_error;
        result->picture = compose_capture_view(planes, toggles);
        return [this, result] {
          state_.composing = false;
          state_.picture = result;
          ++state_.picture_version;
        };
      });
}

}  // namespace ss
