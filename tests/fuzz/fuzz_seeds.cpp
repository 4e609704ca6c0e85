// Writes the seed corpora of the fuzz targets: `fuzz_seeds OUTDIR` fills OUTDIR/<target>/ with
// small files made by the project's own writers (and, where the project has no writer, laid out
// by hand from the format's specification), so every target starts from inputs its reader
// accepts. tests/fuzz/run.sh adds the third-party samples when ../shared is there.
#include "core/anim/pose_track_io.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/colmap_model.hpp"
#include "core/io/gltf_export.hpp"
#include "core/io/image_file.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/png_image.hpp"
#include "core/io/project_file.hpp"
#include "core/io/strand_file.hpp"
#include "core/scan/tof_capture_io.hpp"
#include "tests/fuzz/fuzz_input.hpp"
#include "tests/support/tetra_scene.hpp"

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

namespace fs = std::filesystem;

namespace ss::fuzz {
namespace {

using File = std::vector<std::uint8_t>;

File slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return File(std::istreambuf_iterator<char>(in), {});
}
File text(const std::string& s) {
  return File(s.begin(), s.end());
}

struct SeedWriter {
  fs::path out, work;
  void seed(const std::string& target, const std::string& name, const File& bytes) const {
    fs::create_directories(out / target);
    std::ofstream f(out / target / name, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  }
  // Runs write(path) on a work file and keeps its bytes as a seed.
  template <class F>
  void written(const std::string& target, const std::string& name, F&& write) const {
    const fs::path path = work / name;
    write(path);
    seed(target, name, slurp(path));
  }
};

template <class T>
void put(File& out, T v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
  out.insert(out.end(), p, p + sizeof(T));
}

StrandSetData small_strands() {
  StrandSetData s = StrandSetData::from_polylines(
      {{{0, 1.6f, 0}, {0, 1.55f, 0.01f}, {0, 1.5f, 0.02f}, {0, 1.45f, 0.02f}},
       {{0.02f, 1.6f, 0}, {0.02f, 1.54f, 0}, {0.03f, 1.48f, 0}},
       {{-0.02f, 1.61f, 0.01f}, {-0.03f, 1.5f, 0.02f}}});
  s.colors = PointMatrix::Constant(s.point_count(), 3, 0.3f);
  s.thickness = Eigen::VectorXf::Constant(static_cast<Eigen::Index>(s.point_count()), 8e-5f);
  return s;
}

MeshData labelled_tetra() {
  const Scene scene = test::tetra_and_hair_scene();
  MeshData mesh = *scene.first_of_kind(NodeKind::Mesh)->as<MeshData>();
  mesh.labels = {1, 2, 3, 4};
  return mesh;
}

void strand_seeds(const SeedWriter& w) {
  const StrandSetData s = small_strands();
  const char* const targets[][2] = {{"hair", "strands.hair"},
                                    {"usc_data", "strands.data"},
                                    {"ct2hair_bin", "strands.bin"},
                                    {"strand_ply", "strands.ply"},
                                    {"obj_polylines", "strands.obj"}};
  for (const auto& t : targets)
    w.written(t[0], t[1], [&](const fs::path& p) { write_strands(p, s); });
  // Neural Haircut's point-only PLY: N strands of L points, no strand structure in the file.
  w.seed("strand_ply", "points_only.ply",
         text("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
              "property float z\nend_header\n0 1.6 0\n0 1.5 0.01\n0.02 1.6 0\n0.02 1.5 0\n"));
}

void mesh_seeds(const SeedWriter& w) {
  MeshData mesh = labelled_tetra();
  w.written("mesh_ply", "labelled.ply", [&](const fs::path& p) { write_mesh_file(p, mesh); });
  w.written("mesh_obj", "tetra.obj", [&](const fs::path& p) { write_mesh_file(p, mesh); });
  mesh.labels.clear();
  w.written("mesh_ply", "tetra.ply", [&](const fs::path& p) { write_mesh_file(p, mesh); });
  w.seed("mesh_ply", "ascii.ply",
         text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
              "property float z\nproperty uchar label\nelement face 1\n"
              "property list uchar int vertex_indices\nend_header\n0 0 0 1\n1 0 0 1\n0 1 0 2\n"
              "3 0 1 2\n"));
  // STL (no writer in the project): the tetrahedron in ASCII and binary.
  std::string ascii = "solid tetra\n";
  File binary(80, ' ');
  put<std::uint32_t>(binary, static_cast<std::uint32_t>(mesh.mesh.n_faces()));
  for (const auto f : mesh.mesh.faces()) {
    const auto n = mesh.mesh.normal(f);
    ascii += "facet normal " + std::to_string(n[0]) + " " + std::to_string(n[1]) + " " +
             std::to_string(n[2]) + "\n outer loop\n";
    for (int c = 0; c < 3; ++c) put<float>(binary, n[c]);
    for (const auto v : mesh.mesh.fv_range(f)) {
      const auto p = mesh.mesh.point(v);
      ascii += "  vertex " + std::to_string(p[0]) + " " + std::to_string(p[1]) + " " +
               std::to_string(p[2]) + "\n";
      for (int c = 0; c < 3; ++c) put<float>(binary, p[c]);
    }
    ascii += " endloop\nendfacet\n";
    put<std::uint16_t>(binary, 0);
  }
  ascii += "endsolid tetra\n";
  w.seed("mesh_stl", "ascii.stl", text(ascii));
  w.seed("mesh_stl", "binary.stl", binary);
}

CameraRigData small_rig() {
  CameraRigData rig;
  for (int i = 0; i < 2; ++i) {
    Camera c;
    c.name = "view_" + std::to_string(i) + ".png";
    c.model = i == 0 ? CameraModel::Pinhole : CameraModel::OpenCV;
    c.width = 64;
    c.height = 48;
    c.fx = c.fy = 50;
    c.cx = 32;
    c.cy = 24;
    if (i == 1) c.distortion = {0.01, -0.002, 0.0005, 0.0001};
    c.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d::UnitY()));
    c.translation = Eigen::Vector3d(0.1 * i, -1.5, 2.0);
    rig.cameras.push_back(c);
  }
  return rig;
}

void colmap_text_seeds(const SeedWriter& w) {
  const fs::path dir = w.work / "colmap";
  write_colmap_text(small_rig(), dir);
  w.seed("colmap_text", "written.txt",
         join_parts(
             {slurp(dir / "cameras.txt"), slurp(dir / "images.txt"), slurp(dir / "points3D.txt")}));
  // With a 2D point and a 3D point tracked by it (COLMAP's own layout, comments included).
  w.seed("colmap_text", "tracked.txt",
         join_parts({text("# Camera list\n1 SIMPLE_RADIAL 64 48 50 32 24 0.01\n"),
                     text("# Image list\n1 1 0 0 0 0.1 -1.5 2 1 view_0.png\n10 12 1\n"),
                     text("# 3D point list\n1 0.01 1.6 0.02 200 180 90 0.4 1 0\n")}));
}

void colmap_binary_seeds(const SeedWriter& w) {
  const CameraRigData rig = small_rig();
  File cameras, images, points;
  put<std::uint64_t>(cameras, rig.cameras.size());
  put<std::uint64_t>(images, rig.cameras.size());
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    const Camera& c = rig.cameras[i];
    const bool opencv = c.model == CameraModel::OpenCV;
    put<std::int32_t>(cameras, static_cast<std::int32_t>(i + 1));
    put<std::int32_t>(cameras, opencv ? 4 : 1);  // COLMAP model ids: PINHOLE 1, OPENCV 4
    put<std::uint64_t>(cameras, static_cast<std::uint64_t>(c.width));
    put<std::uint64_t>(cameras, static_cast<std::uint64_t>(c.height));
    for (const double v : {c.fx, c.fy, c.cx, c.cy}) put<double>(cameras, v);
    for (const double v : c.distortion) put<double>(cameras, v);
    put<std::uint32_t>(images, static_cast<std::uint32_t>(i + 1));
    const Eigen::Quaterniond& q = c.rotation;
    for (const double v : {q.w(), q.x(), q.y(), q.z()}) put<double>(images, v);
    for (int k = 0; k < 3; ++k) put<double>(images, c.translation[k]);
    put<std::uint32_t>(images, static_cast<std::uint32_t>(i + 1));
    images.insert(images.end(), c.name.begin(), c.name.end());
    images.push_back(0);
    put<std::uint64_t>(images, 1);  // one 2D point, seen as 3D point 1
    put<double>(images, 10.0);
    put<double>(images, 12.0);
    put<std::int64_t>(images, 1);
  }
  put<std::uint64_t>(points, 1);
  put<std::uint64_t>(points, 1);
  for (const double v : {0.01, 1.6, 0.02}) put<double>(points, v);
  for (const std::uint8_t v : {200, 180, 90}) put<std::uint8_t>(points, v);
  put<double>(points, 0.4);
  put<std::uint64_t>(points, 2);  // track: (image 1, point 0), (image 2, point 0)
  for (const std::int32_t image : {1, 2}) {
    put<std::int32_t>(points, image);
    put<std::int32_t>(points, 0);
  }
  w.seed("colmap_binary", "model.bin", join_parts({cameras, images, points}));
}

// A .npy of a 4 x 4 float64 matrix (format version 1.0).
File npy_matrix(const Eigen::Matrix4d& m) {
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (4, 4), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  File out = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0};
  put<std::uint16_t>(out, static_cast<std::uint16_t>(header.size()));
  out.insert(out.end(), header.begin(), header.end());
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) put<double>(out, m(r, c));
  return out;
}

// A ZIP of stored (uncompressed) entries, as numpy.savez writes them.
File stored_zip(const std::vector<std::pair<std::string, File>>& entries) {
  File out, central;
  for (const auto& entry : entries) {
    const std::string& name = entry.first;
    const File& data = entry.second;
    const auto offset = static_cast<std::uint32_t>(out.size());
    const std::uint32_t crc = crc32(data);
    auto header = [&](File& f, bool central_record) {
      put<std::uint32_t>(f, central_record ? 0x02014b50u : 0x04034b50u);
      if (central_record) put<std::uint16_t>(f, 20);
      for (const std::uint16_t v : {20, 0, 0, 0, 0}) put<std::uint16_t>(f, v);
      put<std::uint32_t>(f, crc);
      put<std::uint32_t>(f, static_cast<std::uint32_t>(data.size()));
      put<std::uint32_t>(f, static_cast<std::uint32_t>(data.size()));
      put<std::uint16_t>(f, static_cast<std::uint16_t>(name.size()));
      put<std::uint16_t>(f, 0);
      if (central_record) {
        for (const std::uint16_t v : {0, 0, 0}) put<std::uint16_t>(f, v);
        put<std::uint32_t>(f, 0);
        put<std::uint32_t>(f, offset);
      }
      f.insert(f.end(), name.begin(), name.end());
    };
    header(out, false);
    out.insert(out.end(), data.begin(), data.end());
    header(central, true);
  }
  const auto central_offset = static_cast<std::uint32_t>(out.size());
  out.insert(out.end(), central.begin(), central.end());
  put<std::uint32_t>(out, 0x06054b50u);
  for (const std::uint16_t v : {0, 0}) put<std::uint16_t>(out, v);
  put<std::uint16_t>(out, static_cast<std::uint16_t>(entries.size()));
  put<std::uint16_t>(out, static_cast<std::uint16_t>(entries.size()));
  put<std::uint32_t>(out, static_cast<std::uint32_t>(central.size()));
  put<std::uint32_t>(out, central_offset);
  put<std::uint16_t>(out, 0);
  return out;
}

void neus_seeds(const SeedWriter& w) {
  std::vector<std::pair<std::string, File>> entries;
  const CameraRigData rig = small_rig();
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    const Camera& c = rig.cameras[i];
    Eigen::Matrix4d K = Eigen::Matrix4d::Identity(), Rt = Eigen::Matrix4d::Identity();
    K(0, 0) = c.fx;
    K(1, 1) = c.fy;
    K(0, 2) = c.cx - 0.5;
    K(1, 2) = c.cy - 0.5;
    Rt.topLeftCorner<3, 3>() = c.rotation.toRotationMatrix();
    Rt.topRightCorner<3, 1>() = c.translation;
    Eigen::Matrix4d scale = Eigen::Matrix4d::Identity() * 0.5;
    scale(3, 3) = 1;
    entries.emplace_back("world_mat_" + std::to_string(i) + ".npy", npy_matrix(K * Rt));
    entries.emplace_back("scale_mat_" + std::to_string(i) + ".npy", npy_matrix(scale));
  }
  w.seed("neus_cameras", "cameras.npz", stored_zip(entries));
}

void image_seeds(const SeedWriter& w) {
  for (const int channels : {1, 2, 3, 4}) {
    Image8 image{6, 4, channels, {}};
    image.pixels.resize(image.expected_size());
    for (std::size_t i = 0; i < image.pixels.size(); ++i)
      image.pixels[i] = static_cast<std::uint8_t>(i * 37);
    w.written("image_png", "c" + std::to_string(channels) + ".png",
              [&](const fs::path& p) { write_png(p, image); });
  }
  Image16 deep{4, 4, 1, {}};
  deep.pixels.resize(deep.expected_size());
  for (std::size_t i = 0; i < deep.pixels.size(); ++i)
    deep.pixels[i] = static_cast<std::uint16_t>(i * 4099);
  w.written("image_png", "deep.png", [&](const fs::path& p) { write_png(p, deep); });
  FloatImage variance{5, 3, {}};
  variance.pixels.resize(variance.pixel_count());
  for (std::size_t i = 0; i < variance.pixels.size(); ++i) variance.pixels[i] = 0.01f * i;
  w.written("image_tiff", "variance.tiff",
            [&](const fs::path& p) { write_float_tiff(p, variance); });
  // JPEG (the project reads but does not write it): grey and colour, baseline and progressive.
  for (const int channels : {1, 3})
    for (const int progressive : {0, 1}) {
      cv::Mat photo(12, 16, CV_8UC(channels));
      for (int i = 0; i < photo.rows * photo.cols * channels; ++i)
        photo.data[i] = static_cast<std::uint8_t>(i * 29);
      std::vector<std::uint8_t> bytes;
      cv::imencode(".jpg", photo, bytes,
                   {cv::IMWRITE_JPEG_QUALITY, 80, cv::IMWRITE_JPEG_PROGRESSIVE, progressive});
      w.seed("image_jpeg", "c" + std::to_string(channels) + (progressive ? "p" : "b") + ".jpg",
             bytes);
    }
  // BMP, grey (a palette) and colour.
  for (const int channels : {1, 3, 4}) {
    cv::Mat photo(5, 7, CV_8UC(channels));
    for (int i = 0; i < photo.rows * photo.cols * channels; ++i)
      photo.data[i] = static_cast<std::uint8_t>(i * 31);
    std::vector<std::uint8_t> bytes;
    cv::imencode(".bmp", photo, bytes);
    w.seed("image_bmp", "c" + std::to_string(channels) + ".bmp", bytes);
  }
}

PoseTrackData small_track() {
  PoseTrackData track;
  for (int f = 0; f < 3; ++f) {
    track.rotations.emplace_back(Eigen::AngleAxisf(0.1f * f, Eigen::Vector3f::UnitY()));
    track.translations.emplace_back(0, 0.01f * f, 0);
  }
  return track;
}

void pose_seeds(const SeedWriter& w) {
  const PoseTrackData track = small_track();
  w.written("pose_json", "track.json",
            [&](const fs::path& p) { anim::write_pose_track(p, track); });
  w.written("pose_csv", "track.csv", [&](const fs::path& p) { anim::write_pose_track(p, track); });
  w.seed("pose_json", "matrix.json",
         text("{\"fps\": 24, \"frames\": [{\"matrix\": [[1,0,0],[0,1,0],[0,0,1]], "
              "\"translation\": [0, 0.01, 0]}, {\"matrix\": [1,0,0,0,1,0,0,0,1]}]}"));
  w.seed("pose_csv", "matrix.csv",
         text("time;r00;r01;r02;r10;r11;r12;r20;r21;r22\r\n0;1;0;0;0;1;0;0;0;1\r\n"
              "0.04;1;0;0;0;1;0;0;0;1\r\n"));
  Scene scene = test::tetra_and_hair_scene();
  BakedAnimation animation;
  animation.rigid_nodes = {scene.first_of_kind(NodeKind::Mesh)->id};
  animation.rotations = track.rotations;
  animation.translations = track.translations;
  for (const char* name : {"track.glb", "track.gltf"})
    w.written("pose_gltf", name, [&](const fs::path& p) { write_gltf(p, scene, {}, &animation); });
}

void tof_seeds(const SeedWriter& w) {
  scan::TofCapture capture;
  scan::TofView view;
  view.name = "view_00";
  view.intrinsics = {4, 3, 5.0, 5.0, 2.0, 1.5};
  scan::TofFrame frame;
  for (int i = 0; i < 12; ++i) {
    frame.depth_m.push_back(i == 5 ? 0.0f : 0.5f + 0.01f * i);
    frame.amplitude.push_back(0.05f * i);
  }
  view.frames.push_back(frame);
  capture.views.push_back(view);
  const fs::path dir = w.work / "tof";
  scan::write_tof_capture(capture, dir);
  w.seed("tof_capture", "capture",
         join_parts({slurp(dir / "capture.json"), slurp(dir / "view_00" / "intrinsics.json"),
                     slurp(dir / "view_00" / "depth_0000.png"),
                     slurp(dir / "view_00" / "amplitude_0000.png")}));
}

Scene project_scene() {
  Scene scene = test::tetra_and_hair_scene();
  const NodeId tetra = scene.first_of_kind(NodeKind::Mesh)->id;
  scene.add("Head", std::make_shared<const MeshData>(labelled_tetra()));
  auto guides = std::make_shared<GuideSetData>();
  guides->curves = small_strands();
  guides->mesh = tetra;
  guides->root_faces = {0, 1, -1};
  guides->root_barycentric = PointMatrix::Constant(3, 3, 1.0f / 3);
  scene.add("Guides", std::shared_ptr<const GuideSetData>(guides));
  scene.add("Cameras", std::make_shared<const CameraRigData>(small_rig()));
  auto layer = std::make_shared<ImageLayerData>();
  layer->semantic = ImageSemantic::Mask;
  layer->camera_index = 0;
  layer->width = 2;
  layer->height = 2;
  layer->channels = 1;
  layer->pixels = {0, 1, 1, 0};
  scene.add("Mask", std::shared_ptr<const ImageLayerData>(layer));
  scene.add("Track", std::make_shared<const PoseTrackData>(small_track()));
  return scene;
}

std::uint64_t u64_at(const File& f, std::size_t at) {
  std::uint64_t v = 0;
  std::memcpy(&v, f.data() + at, 8);
  return v;
}

void project_seeds(const SeedWriter& w) {
  const Scene scene = project_scene();
  const fs::path path = w.work / "scene.ssproj";
  save_project(scene, path, nlohmann::json{{"workspace", "Groom"}});
  const File file = slurp(path);
  w.seed("project", "scene.ssproj", file);
  // The checksummed target's input: manifest, then the data section (docs/project-format.md).
  const std::size_t trailer = file.size() - 40;
  const std::uint64_t manifest_offset = u64_at(file, trailer),
                      manifest_size = u64_at(file, trailer + 8);
  const File manifest(file.begin() + static_cast<std::ptrdiff_t>(manifest_offset),
                      file.begin() + static_cast<std::ptrdiff_t>(manifest_offset + manifest_size));
  const File data(file.begin() + 16, file.begin() + static_cast<std::ptrdiff_t>(manifest_offset));
  w.seed("project_checksummed", "scene", join_parts({manifest, data}));
}

void gltf_seeds(const SeedWriter& w) {
  Scene scene = test::tetra_and_hair_scene();
  scene.add("Cameras", std::make_shared<const CameraRigData>(small_rig()));
  for (const char* name : {"scene.glb", "scene.gltf"})
    w.written("gltf_import", name, [&](const fs::path& p) { write_gltf(p, scene); });
}

}  // namespace
}  // namespace ss::fuzz

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds OUTDIR\n");
    return 2;
  }
  try {
    ss::fuzz::SeedWriter w{argv[1], fs::path(argv[1]) / ".work"};
    fs::create_directories(w.work);
    ss::fuzz::strand_seeds(w);
    ss::fuzz::mesh_seeds(w);
    ss::fuzz::colmap_text_seeds(w);
    ss::fuzz::colmap_binary_seeds(w);
    ss::fuzz::neus_seeds(w);
    ss::fuzz::image_seeds(w);
    ss::fuzz::pose_seeds(w);
    ss::fuzz::tof_seeds(w);
    ss::fuzz::project_seeds(w);
    ss::fuzz::gltf_seeds(w);
    fs::remove_all(w.work);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
