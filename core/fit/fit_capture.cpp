#include "core/fit/fit_capture.hpp"

#include "core/fit/capture_head.hpp"

#include "core/capture/capture_folder.hpp"
#include "core/capture/capture_scene.hpp"
#include "core/capture/undistort.hpp"
#include "core/io/file_error.hpp"
#include "core/io/image_file.hpp"
#include "core/io/mesh_file.hpp"
#include "core/orientation/orientation_map.hpp"

#include <cmath>
#include <fstream>
#include <numbers>
#include <stdexcept>

namespace ss::fit {

namespace {

namespace fs = std::filesystem;

std::vector<std::uint8_t> mask_bytes(const ImageLayerData& layer) {
  std::vector<std::uint8_t> out(layer.pixels.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = layer.pixels[i] > 0.5f ? 255 : 0;
  return out;
}

// The folder's head.obj in metres and y up, or null when it has none.
std::shared_ptr<MeshData> folder_head(const CaptureFolder& folder) {
  if (folder.head_mesh.empty()) return nullptr;
  return std::make_shared<MeshData>(read_capture_head(folder));
}

// The mesh at `path` (metres, y up), or the folder's head.obj, or null when neither.
std::shared_ptr<MeshData> given_head(const CaptureFolder& folder, const fs::path& path) {
  if (path.empty()) return folder_head(folder);
  auto head = std::make_shared<MeshData>(read_mesh_file(path));
  head->source_path = path.string();
  head->update_normals();
  return head;
}

// head_for_capture with the mesh's file in its messages (FileError naming it, or the folder).
CaptureHead head_for_views(const CaptureFolder& folder, const std::vector<FitViewInput>& views,
                           std::shared_ptr<const MeshData> mesh, JobProgress* progress) {
  CaptureHeadOptions o;
  o.mesh = mesh;
  o.progress = progress;
  if (mesh) o.mesh_name = fs::path(mesh->source_path).filename().string();
  try {
    CaptureHead built = head_for_capture(views, o);
    if (mesh) built.head->source_path = mesh->source_path;
    return built;
  } catch (const std::invalid_argument& e) {
    throw FileError(mesh ? fs::path(mesh->source_path) : folder.root,
                    std::string("no head for the scalp: ") + e.what());
  }
}

// The head of the fit: a labelled mesh as it is, else the one head_for_capture finds.
std::shared_ptr<const MeshData> fit_head(const CaptureFolder& folder,
                                         const FitCaptureOptions& options, FitCapture& capture) {
  std::shared_ptr<MeshData> head = options.head_data
                                       ? std::make_shared<MeshData>(*options.head_data)
                                       : given_head(folder, options.head_mesh);
  if (head && head->has_labels()) {
    if (head->count_label(RegionLabel::Scalp) == 0)
      throw FileError(head->source_path, "empty scalp: no vertex is labelled scalp");
    return head;
  }
  const CaptureHead built = head_for_views(folder, capture.views, head, nullptr);
  capture.notes.push_back("head: " + built.method);
  for (const std::string& note : built.notes) capture.notes.push_back("head: " + note);
  return built.head;
}

// The cameras and masks of every view (no orientation), for finding the head.
std::vector<FitViewInput> read_view_masks(const CaptureFolder& folder, JobProgress* progress) {
  std::vector<FitViewInput> views;
  for (std::size_t i = 0; i < folder.rig.cameras.size(); ++i) {
    throw_if_cancelled(progress);
    set_job_fraction(progress, 0.2 * i / folder.rig.cameras.size());
    std::vector<std::string> problems;
    const CaptureViewPlaneFiles planes = read_capture_view_planes(folder, i, problems);
    if (!problems.empty()) throw std::runtime_error(problems.front());
    if (!planes.hair_mask) continue;
    FitViewInput view;
    view.camera = undistorted_camera(folder.rig.cameras[i]);
    view.hair_mask = mask_bytes(*planes.hair_mask);
    if (planes.body_mask) view.body_mask = mask_bytes(*planes.body_mask);
    views.push_back(std::move(view));
  }
  if (views.empty()) throw FileError(folder.root, "no view has a hair mask (masks/hair/)");
  return views;
}

}  // namespace

FitCapture load_fit_capture(const fs::path& dir, const FitCaptureOptions& options,
                            const std::function<bool(double)>& progress) {
  const CaptureFolder folder = scan_capture_folder(dir);
  FitCapture capture;
  capture.ground_truth = folder.ground_truth;
  capture.scale = folder.scale;
  capture.up = folder.up;
  const std::size_t V = folder.rig.cameras.size();
  if (V == 0) throw FileError(dir, "the capture has no cameras");
  std::size_t computed = 0;
  for (std::size_t i = 0; i < V; ++i) {
    if (progress && !progress(0.9 * i / V)) throw std::runtime_error("cancelled");
    const Camera& cam = folder.rig.cameras[i];
    const CaptureViewFiles& files = folder.views[i];
    std::vector<std::string> problems;
    CaptureViewPlaneFiles planes = read_capture_view_planes(folder, i, problems);
    if (!problems.empty()) throw std::runtime_error(problems.front());
    if (!planes.hair_mask)
      throw FileError(files.image.empty() ? dir / cam.name : files.image,
                      "view '" + files.name + "' has no hair mask (masks/hair/" + files.name +
                          ".png); the fit needs one per view");
    FitViewInput view;
    view.camera = undistorted_camera(cam);
    view.hair_mask = mask_bytes(*planes.hair_mask);
    if (planes.body_mask) view.body_mask = mask_bytes(*planes.body_mask);
    if (planes.orientation) {
      view.angle = planes.orientation->pixels;
      if (planes.variance) view.variance = planes.variance->pixels;
      for (float a : view.angle)
        if (!std::isfinite(a)) throw FileError(files.orientation, "non-finite orientation value");
    } else {
      if (!options.compute_missing_maps)
        throw FileError(files.image.empty() ? dir / cam.name : files.image,
                        "view '" + files.name + "' has no orientation map (orientation/" +
                            files.name + ".png); run `strand-studio orient` first");
      if (files.image.empty())
        throw FileError(dir / cam.name,
                        "view '" + files.name + "' has neither an orientation map nor a photo");
      if (has_distortion(cam))
        throw FileError(files.image,
                        "camera has lens distortion: compute its orientation map "
                        "with `strand-studio orient` first");
      const RgbImage photo = read_rgb_image(files.image);
      if (photo.width != cam.width || photo.height != cam.height)
        throw FileError(files.image, std::to_string(photo.width) + "x" +
                                         std::to_string(photo.height) + " image, the camera is " +
                                         std::to_string(cam.width) + "x" +
                                         std::to_string(cam.height));
      MaskImage mask;
      mask.width = cam.width;
      mask.height = cam.height;
      mask.pixels = view.hair_mask;
      OrientationOptions oo;
      oo.mask = &mask;
      oo.threads = options.threads;
      const OrientationMap map = compute_orientation_map(photo, oo);
      view.angle.resize(map.pixel_count());
      for (std::size_t p = 0; p < map.pixel_count(); ++p)
        view.angle[p] = static_cast<float>(map.bins[p] * std::numbers::pi / 180.0);
      view.variance = map.variance;
      ++computed;
    }
    capture.views.push_back(std::move(view));
  }
  if (computed > 0)
    capture.notes.push_back("computed orientation maps for " + std::to_string(computed) + " of " +
                            std::to_string(V) + " views (the folder has none for them)");

  if (progress && !progress(0.9)) throw std::runtime_error("cancelled");
  capture.head = fit_head(folder, options, capture);
  if (progress && !progress(1.0)) throw std::runtime_error("cancelled");
  return capture;
}

CaptureHead find_capture_head(const fs::path& dir, const CaptureHeadRequest& request,
                              JobProgress* progress) {
  const CaptureFolder folder = scan_capture_folder(dir);
  const std::vector<FitViewInput> views = read_view_masks(folder, progress);
  std::shared_ptr<const MeshData> mesh = request.mesh;
  if (!mesh && !request.use_template) mesh = given_head(folder, request.mesh_file);
  return head_for_views(folder, views, mesh, progress);
}

}  // namespace ss::fit
