#include "core/capture/capture_scene.hpp"

#include "core/capture/undistort.hpp"
#include "core/io/file_error.hpp"
#include "core/io/image_file.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/png_image.hpp"
#include "core/io/strand_file.hpp"
#include "core/io/text_words.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace fs = std::filesystem;

namespace ss {

CameraLayers find_camera_layers(const Scene& scene, NodeId rig, int camera) {
  CameraLayers out;
  for (NodeId id : scene.children(rig)) {
    const Node& node = *scene.find(id);
    auto layer = node.as<ImageLayerData>();
    if (!layer || layer->camera_index != camera) continue;
    switch (layer->semantic) {
      case ImageSemantic::Mask:
        out.hair_mask = layer, out.hair_mask_node = id;
        break;
      case ImageSemantic::BodyMask:
        out.body_mask = layer, out.body_mask_node = id;
        break;
      case ImageSemantic::Orientation:
        out.orientation = layer, out.orientation_node = id;
        break;
      case ImageSemantic::Variance:
        out.variance = layer, out.variance_node = id;
        break;
      default:
        break;
    }
  }
  return out;
}

NodeId set_camera_layer(Scene& scene, NodeId rig, ImageLayerData layer) {
  const CameraLayers existing = find_camera_layers(scene, rig, layer.camera_index);
  NodeId id = 0;
  switch (layer.semantic) {
    case ImageSemantic::Mask:
      id = existing.hair_mask_node;
      break;
    case ImageSemantic::BodyMask:
      id = existing.body_mask_node;
      break;
    case ImageSemantic::Orientation:
      id = existing.orientation_node;
      break;
    case ImageSemantic::Variance:
      id = existing.variance_node;
      break;
    default:
      break;
  }
  auto payload = std::make_shared<const ImageLayerData>(std::move(layer));
  if (id) {
    scene.set_payload(id, payload);
    return id;
  }
  std::string name = "camera " + std::to_string(payload->camera_index);
  if (const Node* rig_node = scene.find(rig))
    if (auto data = rig_node->as<CameraRigData>();
        data && payload->camera_index >= 0 &&
        payload->camera_index < static_cast<int>(data->cameras.size()))
      name = fs::path(data->cameras[static_cast<std::size_t>(payload->camera_index)].name)
                 .stem()
                 .string();
  const char* label = payload->semantic == ImageSemantic::Mask
                          ? "hair mask"
                          : image_semantic_name(payload->semantic);
  return scene.add(
      name + " " + (payload->semantic == ImageSemantic::BodyMask ? "body mask" : label), payload,
      rig);
}

namespace {

ImageLayerData plane(ImageSemantic semantic, int camera, int width, int height,
                     const fs::path& source) {
  ImageLayerData d;
  d.semantic = semantic;
  d.camera_index = camera;
  d.width = width;
  d.height = height;
  d.channels = 1;
  d.source_path = source.string();
  d.pixels.resize(static_cast<std::size_t>(width) * height);
  return d;
}

void check_size(const fs::path& file, int width, int height, const Camera& camera) {
  if (width != camera.width || height != camera.height)
    throw FileError(file, "is " + std::to_string(width) + "x" + std::to_string(height) +
                              " but camera " + quote_token(camera.name) + " is " +
                              std::to_string(camera.width) + "x" + std::to_string(camera.height));
}

ImageLayerData read_mask_plane(const fs::path& file, ImageSemantic semantic, int index,
                               const Camera& camera) {
  const MaskImage mask = read_mask_image(file);
  check_size(file, mask.width, mask.height, camera);
  ImageLayerData d = plane(semantic, index, mask.width, mask.height, file);
  for (std::size_t i = 0; i < d.pixels.size(); ++i) d.pixels[i] = mask.pixels[i] > 127 ? 1.f : 0.f;
  d.pixels = undistort_plane(camera, d.pixels, ResampleFilter::Nearest);
  return d;
}

}  // namespace

CaptureViewPlaneFiles read_capture_view_planes(const CaptureFolder& folder, std::size_t view,
                                               std::vector<std::string>& problems) {
  CaptureViewPlaneFiles out;
  if (view >= folder.views.size() || view >= folder.rig.cameras.size()) return out;
  const CaptureViewFiles& files = folder.views[view];
  const Camera& camera = folder.rig.cameras[view];
  const int index = static_cast<int>(view);
  // A file that cannot be read leaves its layer out, and the problem says which layer.
  auto attempt = [&](const fs::path& file, const char* layer, auto&& read) {
    if (file.empty()) return;
    try {
      read();
    } catch (const std::exception& e) {
      problems.push_back(std::string(e.what()) + " (" + layer + " of camera " +
                         quote_token(camera.name) + " left out)");
    }
  };
  attempt(files.hair_mask, "hair mask", [&] {
    out.hair_mask = read_mask_plane(files.hair_mask, ImageSemantic::Mask, index, camera);
  });
  attempt(files.body_mask, "body mask", [&] {
    out.body_mask = read_mask_plane(files.body_mask, ImageSemantic::BodyMask, index, camera);
  });
  attempt(files.orientation, "orientation map", [&] {
    const Image8 bins = read_png8(files.orientation);
    check_size(files.orientation, bins.width, bins.height, camera);
    if (bins.channels != 1)
      throw FileError(files.orientation,
                      "has " + std::to_string(bins.channels) +
                          " channels; an orientation map has one (the bin in degrees)");
    ImageLayerData d =
        plane(ImageSemantic::Orientation, index, bins.width, bins.height, files.orientation);
    for (std::size_t i = 0; i < d.pixels.size(); ++i) {
      if (bins.pixels[i] > 179)
        throw FileError(files.orientation, "pixel " + std::to_string(i % bins.width) + "," +
                                               std::to_string(i / bins.width) + " holds " +
                                               std::to_string(bins.pixels[i]) +
                                               ", above the largest bin 179");
      d.pixels[i] = static_cast<float>(bins.pixels[i]) * std::numbers::pi_v<float> / 180.f;
    }
    d.pixels = undistort_plane(camera, d.pixels, ResampleFilter::Nearest);
    out.orientation = std::move(d);
  });
  attempt(files.variance, "variance map", [&] {
    const FloatImage var = read_float_tiff(files.variance);
    check_size(files.variance, var.width, var.height, camera);
    ImageLayerData d = plane(ImageSemantic::Variance, index, var.width, var.height, files.variance);
    for (std::size_t i = 0; i < d.pixels.size(); ++i) {
      if (!std::isfinite(var.pixels[i]) || var.pixels[i] < 0.f)
        throw FileError(files.variance, "pixel " + std::to_string(i % var.width) + "," +
                                            std::to_string(i / var.width) +
                                            " is not a finite, non-negative variance");
      d.pixels[i] = var.pixels[i];
    }
    d.pixels = undistort_plane(camera, d.pixels, ResampleFilter::Nearest);
    out.variance = std::move(d);
  });
  return out;
}

CaptureNodes add_capture_to_scene(Scene& scene, const CaptureFolder& folder,
                                  std::vector<std::string>& problems,
                                  const std::function<bool(double)>& progress) {
  // Read everything first so a cancel leaves the scene untouched.
  std::vector<CaptureViewPlaneFiles> planes(folder.views.size());
  for (std::size_t v = 0; v < folder.views.size(); ++v) {
    if (progress && !progress(static_cast<double>(v) / (folder.views.size() + 2)))
      throw std::runtime_error("cancelled");
    planes[v] = read_capture_view_planes(folder, v, problems);
  }
  std::shared_ptr<const StrandSetData> truth;
  if (!folder.ground_truth.empty()) {
    try {
      StrandImportOptions options;
      options.scale = static_cast<float>(folder.scale);
      options.up = folder.up;
      truth = std::make_shared<const StrandSetData>(read_strands(folder.ground_truth, options));
    } catch (const std::exception& e) {
      problems.push_back(e.what());
    }
  }
  std::shared_ptr<MeshData> head;
  if (!folder.head_mesh.empty()) {
    try {
      head = std::make_shared<MeshData>(read_capture_head(folder));
    } catch (const std::exception& e) {
      problems.push_back(e.what());
      head.reset();
    }
  }
  if (progress && !progress(1.0)) throw std::runtime_error("cancelled");

  CaptureNodes nodes;
  nodes.rig = scene.add("Cameras", std::make_shared<const CameraRigData>(folder.rig));
  for (auto& view : planes)
    for (auto* layer : {&view.hair_mask, &view.body_mask, &view.orientation, &view.variance})
      if (*layer) set_camera_layer(scene, nodes.rig, std::move(**layer));
  if (head) nodes.head = scene.add("Head", std::shared_ptr<const MeshData>(head));
  if (truth) nodes.ground_truth = scene.add("Ground truth", truth);
  return nodes;
}

Scene read_capture_scene(const std::filesystem::path& folder, std::vector<std::string>& problems,
                         JobProgress* progress) {
  set_job_status(progress, "reading cameras");
  const CaptureFolder capture = scan_capture_folder(folder);
  problems = capture.problems;
  Scene scene;
  set_job_status(progress, "reading masks and maps");
  add_capture_to_scene(scene, capture, problems, [progress](double f) {
    set_job_fraction(progress, f);
    return !job_cancelled(progress);
  });
  return scene;
}

}  // namespace ss
