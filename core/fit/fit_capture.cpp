#include "core/fit/fit_capture.hpp"

#include "core/capture/capture_folder.hpp"
#include "core/capture/capture_scene.hpp"
#include "core/capture/undistort.hpp"
#include "core/io/file_error.hpp"
#include "core/io/image_file.hpp"
#include "core/io/mesh_file.hpp"
#include "core/orientation/orientation_map.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <nlohmann/json.hpp>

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

// Labels for a synthetic capture's unlabelled head.obj from the procedural head it was made of.
bool label_synthetic_head(const fs::path& root, MeshData& head, std::string* note) {
  std::ifstream in(root / "capture.json");
  if (!in) return false;
  nlohmann::json meta;
  try {
    in >> meta;
  } catch (const std::exception&) {
    return false;
  }
  if (!meta.is_object() || meta.value("source", std::string()) != "synth-capture") return false;
  synthetic::HeadParams params;
  params.seed = meta.value("seed", std::uint64_t{1});
  const MeshData ref = synthetic::make_head_bust(params);
  if (ref.mesh.n_vertices() != head.mesh.n_vertices()) return false;
  for (std::size_t v = 0; v < ref.mesh.n_vertices(); ++v) {
    const TriMesh::VertexHandle h(static_cast<int>(v));
    if ((ref.mesh.point(h) - head.mesh.point(h)).norm() > 1e-4f) return false;
  }
  head.labels = ref.labels;
  *note = "scalp labels of head.obj taken from the synthetic head of seed " +
          std::to_string(params.seed);
  return true;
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

  auto head = std::make_shared<MeshData>();
  if (!options.head_mesh.empty()) {
    *head = read_mesh_file(options.head_mesh);
    head->source_path = options.head_mesh.string();
  } else {
    if (folder.head_mesh.empty())
      throw FileError(dir, "no head mesh (head.obj) for the scalp; give one with its labels");
    *head = read_mesh_file(folder.head_mesh);
    head->source_path = folder.head_mesh.string();
    const float scale = static_cast<float>(folder.scale);
    for (auto v : head->mesh.vertices()) {
      auto p = head->mesh.point(v) * scale;
      if (folder.up == 'z') p = TriMesh::Point(p[0], p[2], -p[1]);
      head->mesh.set_point(v, p);
    }
  }
  head->update_normals();
  if (!head->has_labels()) {
    std::string note;
    if (!label_synthetic_head(folder.root, *head, &note))
      throw FileError(head->source_path,
                      "the head mesh has no region labels, so no scalp to "
                      "root strands on (give a PLY with a 'label' property)");
    capture.notes.push_back(note);
  }
  if (head->count_label(RegionLabel::Scalp) == 0)
    throw FileError(head->source_path, "empty scalp: no vertex is labelled scalp");
  capture.head = head;
  if (progress && !progress(1.0)) throw std::runtime_error("cancelled");
  return capture;
}

}  // namespace ss::fit
