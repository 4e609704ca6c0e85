#include "core/capture/capture_folder.hpp"

#include "core/io/colmap_model.hpp"
#include "core/io/file_error.hpp"
#include "core/io/image_file.hpp"
#include "core/io/json_error.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/neus_cameras.hpp"
#include "core/io/text_words.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <iterator>
#include <map>
#include <set>

namespace fs = std::filesystem;

namespace ss {

MeshData read_capture_head(const CaptureFolder& folder) {
  if (folder.head_mesh.empty()) throw FileError(folder.root, "the capture has no head.obj");
  MeshData head = read_mesh_file(folder.head_mesh);
  head.source_path = folder.head_mesh.string();
  const float scale = static_cast<float>(folder.scale);
  for (auto v : head.mesh.vertices()) {
    auto p = head.mesh.point(v) * scale;
    if (folder.up == 'z') p = TriMesh::Point(p[0], p[2], -p[1]);
    head.mesh.set_point(v, p);
  }
  head.update_normals();
  return head;
}

bool is_image_file(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff" ||
         ext == ".bmp";
}

void convert_rig_to_metres_y_up(CameraRigData& rig, double scale, char up) {
  // x_world' = M x_world with M the z-up to y-up rotation; x_cam = R x + t = R M^T x' + t.
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  if (up == 'z') m << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  for (Camera& c : rig.cameras) {
    c.rotation = Eigen::Quaterniond(c.rotation.toRotationMatrix() * m.transpose()).normalized();
    c.translation *= scale;
  }
}

namespace {

fs::path first_existing_dir(const fs::path& root, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    std::error_code ec;
    if (fs::is_directory(root / name, ec)) return root / name;
  }
  return {};
}

// Files of `dir` (not recursive) by stem; the first in name order wins, the others are problems.
std::map<std::string, fs::path> files_by_stem(const fs::path& dir, bool images_only,
                                              std::vector<std::string>& problems) {
  std::map<std::string, fs::path> out;
  if (dir.empty()) return out;
  std::vector<fs::path> entries;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_regular_file(ec)) entries.push_back(entry.path());
  std::sort(entries.begin(), entries.end());
  for (const fs::path& p : entries) {
    if (images_only && !is_image_file(p)) {
      problems.push_back(p.string() + ": not an image file, ignored");
      continue;
    }
    const std::string stem = p.stem().string();
    if (!out.emplace(stem, p).second)
      problems.push_back(p.string() + ": another file of the same name, " +
                         out[stem].filename().string() + ", is used");
  }
  return out;
}

void read_capture_json(const fs::path& file, CaptureFolder& folder) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FileError(file, "cannot be opened");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw FileError(file, "cannot be read");
  const nlohmann::json j = parse_json_text(file, text);
  if (!j.is_object()) throw FileError(file, "expected a JSON object");
  if (j.contains("units")) {
    const auto& u = j["units"];
    if (u == "m")
      folder.scale = 1.0;
    else if (u == "cm")
      folder.scale = 0.01;
    else if (u == "mm")
      folder.scale = 0.001;
    else
      throw FileError(file, "units must be \"m\", \"cm\" or \"mm\", not " +
                                quote_token(u.is_string() ? u.get<std::string>() : u.dump()));
  }
  if (j.contains("up")) {
    const auto& u = j["up"];
    if (u == "y" || u == "z")
      folder.up = u.get<std::string>()[0];
    else
      throw FileError(file, "up must be \"y\" or \"z\", not " +
                                quote_token(u.is_string() ? u.get<std::string>() : u.dump()));
  }
}

fs::path colmap_model_dir(const fs::path& root) {
  for (const fs::path& d : {root / "sparse" / "0", root / "sparse"}) {
    std::error_code ec;
    if (fs::exists(d / "cameras.bin", ec) || fs::exists(d / "cameras.txt", ec)) return d;
  }
  return {};
}

}  // namespace

CaptureFolder scan_capture_folder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw FileError(dir, "not a folder");
  CaptureFolder folder;
  folder.root = dir;
  if (fs::is_regular_file(dir / "capture.json", ec))
    read_capture_json(dir / "capture.json", folder);

  const fs::path images_dir = first_existing_dir(dir, {"images", "image"});
  if (images_dir.empty()) throw FileError(dir, "no images/ folder");
  const auto images = files_by_stem(images_dir, true, folder.problems);

  if (const fs::path model = colmap_model_dir(dir); !model.empty()) {
    folder.camera_source = model;
    folder.rig = read_colmap_model(model, images_dir).rig;
    if (folder.rig.cameras.empty()) {
      const bool binary = fs::is_regular_file(model / "cameras.bin", ec) &&
                          fs::is_regular_file(model / "images.bin", ec);
      throw FileError(model / (binary ? "images.bin" : "images.txt"), "no images in the model");
    }
  } else {
    fs::path npz;
    for (const char* name : {"cameras.npz", "cameras_sphere.npz"})
      if (fs::is_regular_file(dir / name, ec)) {
        npz = dir / name;
        break;
      }
    if (npz.empty())
      throw FileError(dir, "no cameras: expected a COLMAP model in sparse/0/ or cameras.npz");
    if (images.empty()) throw FileError(images_dir, "no image files");
    // cameras.npz does not store the image size; NeuS data has one size for all images.
    const fs::path first = images.begin()->second;
    // The project's image reader, so that a damaged first photo is a FileError saying why.
    const RgbImage first_image = read_rgb_image(first);
    folder.camera_source = npz;
    folder.rig =
        read_neus_cameras(npz, first_image.width, first_image.height, images_dir, NeusSpace::World);
  }
  convert_rig_to_metres_y_up(folder.rig, folder.scale, folder.up);

  const fs::path hair_dir = first_existing_dir(dir, {"masks/hair", "hair_mask"});
  const fs::path body_dir = first_existing_dir(dir, {"masks/body", "mask"});
  const fs::path orientation_dir = first_existing_dir(dir, {"orientation", "orientation_maps"});
  const fs::path variance_dir = first_existing_dir(dir, {"variance"});
  auto hair = files_by_stem(hair_dir, true, folder.problems);
  auto body = files_by_stem(body_dir, true, folder.problems);
  auto orientation = files_by_stem(orientation_dir, true, folder.problems);
  auto variance = files_by_stem(variance_dir, true, folder.problems);

  std::set<std::string> used;
  std::size_t with_image = 0;
  for (Camera& camera : folder.rig.cameras) {
    CaptureViewFiles view;
    const fs::path named =
        camera.image_path.empty() ? fs::path(camera.name) : fs::path(camera.image_path);
    view.name = named.stem().string();
    if (auto it = images.find(view.name); it != images.end()) {
      view.image = it->second;
      ++with_image;
    } else {
      folder.problems.push_back((images_dir / named.filename()).string() + ": missing, camera " +
                                quote_token(camera.name) + " has no image");
    }
    camera.image_path = view.image.string();
    auto take = [&](std::map<std::string, fs::path>& files) {
      auto it = files.find(view.name);
      if (it == files.end()) return fs::path();
      fs::path p = it->second;
      files.erase(it);
      return p;
    };
    view.hair_mask = take(hair);
    view.body_mask = take(body);
    view.orientation = take(orientation);
    view.variance = take(variance);
    camera.mask_path = view.hair_mask.string();
    used.insert(view.name);
    folder.views.push_back(std::move(view));
  }
  for (const auto& [stem, path] : images)
    if (!used.count(stem)) folder.problems.push_back(path.string() + ": no camera for this image");
  for (const auto* rest : {&hair, &body, &orientation, &variance})
    for (const auto& [stem, path] : *rest)
      folder.problems.push_back(path.string() + ": matches no view, ignored");
  if (with_image == 0)
    throw FileError(images_dir, "none of the " + std::to_string(folder.rig.cameras.size()) +
                                    " cameras of " + folder.camera_source.string() +
                                    " has its image here");

  if (fs::is_regular_file(dir / "strands.hair", ec)) folder.ground_truth = dir / "strands.hair";
  if (fs::is_regular_file(dir / "head.obj", ec)) folder.head_mesh = dir / "head.obj";
  return folder;
}

}  // namespace ss
