#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/project_file.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using nlohmann::json;

namespace ss {
namespace {

std::vector<std::uint8_t> slurp(const fs::path& p) {
  return read_file_bytes(p);
}

void spit(const fs::path& p, std::span<const std::uint8_t> bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

std::size_t count_temporaries(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (is_atomic_temporary_name(e.path().filename().string())) ++n;
  return n;
}

PointMatrix random_points(std::mt19937& rng, Eigen::Index rows, float lo, float hi) {
  std::uniform_real_distribution<float> u(lo, hi);
  PointMatrix m(rows, 3);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = u(rng);
  return m;
}

// A strand set whose strands have between 2 and 11 points.
StrandSetData variable_strands(std::mt19937& rng, std::size_t strands) {
  StrandSetData d;
  d.offsets.push_back(0);
  for (std::size_t s = 0; s < strands; ++s)
    d.offsets.push_back(d.offsets.back() + 2 + (rng() % 10));
  const Eigen::Index points = d.offsets.back();
  d.positions = random_points(rng, points, -0.2f, 0.2f);
  d.colors = random_points(rng, points, 0.f, 1.f);
  d.root_normals = random_points(rng, static_cast<Eigen::Index>(strands), -1.f, 1.f);
  d.thickness = Eigen::VectorXf::LinSpaced(points, 1e-4f, 5e-5f);
  return d;
}

std::shared_ptr<MeshData> grid_mesh(int n) {
  auto d = std::make_shared<MeshData>();
  std::vector<TriMesh::VertexHandle> v;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      v.push_back(d->mesh.add_vertex(
          TriMesh::Point(0.01f * i, 0.02f * std::sin(0.7f * i * j), 0.013f * j)));
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const auto a = v[j * n + i], b = v[j * n + i + 1], c = v[(j + 1) * n + i],
                 e = v[(j + 1) * n + i + 1];
      d->mesh.add_face(a, c, b);
      d->mesh.add_face(b, c, e);
    }
  d->update_normals();
  for (std::size_t i = 0; i < d->mesh.n_vertices(); ++i)
    d->labels.push_back(static_cast<std::uint8_t>(i % 5));
  d->source_path = "/data/heads/ref_head.obj";
  return d;
}

struct FullScene {
  Scene scene;
  NodeId group = 0, mesh = 0, hair = 0, guides = 0, rig = 0, layer = 0, pose = 0, loose = 0;
};

// A scene with every node kind, a group with children, hidden and selected nodes, transforms,
// and a gap in the ids (a removed node).
void build_full_scene(FullScene& f) {
  std::mt19937 rng(7);
  Scene& s = f.scene;
  Transform head_t;
  head_t.translation = {0.1f, 1.6f, -0.05f};
  head_t.rotation = Eigen::Quaternionf(Eigen::AngleAxisf(0.3f, Eigen::Vector3f(0, 1, 0)));
  head_t.scale = {1.0f, 1.1f, 0.95f};
  f.group = s.add("Head group", Payload(), 0, head_t);
  const NodeId removed = s.add("Scratch", Payload());
  s.remove(removed);

  auto mesh = grid_mesh(6);
  const auto mesh_faces = static_cast<int>(mesh->mesh.n_faces());
  f.mesh = s.add("Head", std::shared_ptr<const MeshData>(mesh), f.group);

  auto hair = std::make_shared<StrandSetData>(variable_strands(rng, 40));
  Transform hair_t;
  hair_t.translation = {0.0f, 0.01f, 0.0f};
  f.hair = s.add("Hair", std::shared_ptr<const StrandSetData>(hair), f.group, hair_t);

  auto guides = std::make_shared<GuideSetData>();
  guides->curves = variable_strands(rng, 5);
  guides->curves.colors.resize(0, 3);  // optional arrays may be empty
  guides->curves.thickness.resize(0);
  guides->mesh = f.mesh;
  guides->root_faces = {0, 3, -1, mesh_faces - 1, 7};
  guides->root_barycentric = random_points(rng, 5, 0.f, 1.f);
  guides->guide_colors = random_points(rng, 5, 0.f, 1.f);
  f.guides = s.add("Guides", std::shared_ptr<const GuideSetData>(guides), f.group);

  auto rig = std::make_shared<CameraRigData>();
  Camera a;
  a.name = "cam_000";
  a.model = CameraModel::Pinhole;
  a.width = 1920;
  a.height = 1080;
  a.fx = 1500.25;
  a.fy = 1499.75;
  a.cx = 960.5;
  a.cy = 540.125;
  a.rotation = Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2).normalized();
  a.translation = {0.1, -0.2, 2.5};
  a.image_path = "images/cam_000.png";
  Camera b = a;
  b.name = "cam_001 (side)";
  b.model = CameraModel::OpenCV;
  b.distortion = {-0.12, 0.034, 1e-4, -2e-5};
  b.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(1.2, Eigen::Vector3d(0, 1, 0)));
  b.mask_path = "masks/cam_001.png";
  rig->cameras = {a, b};
  f.rig = s.add("Cameras", std::shared_ptr<const CameraRigData>(rig));

  auto layer = std::make_shared<ImageLayerData>();
  layer->semantic = ImageSemantic::Orientation;
  layer->camera_index = 1;
  layer->width = 8;
  layer->height = 6;
  layer->channels = 2;
  layer->pixels.resize(layer->expected_size());
  for (std::size_t i = 0; i < layer->pixels.size(); ++i)
    layer->pixels[i] = std::sin(0.37f * static_cast<float>(i));
  layer->pixels[5] = std::numeric_limits<float>::infinity();  // image layers may hold inf
  layer->source_path = "orient/cam_001.png";
  f.layer = s.add("Orientation cam_001", std::shared_ptr<const ImageLayerData>(layer), f.rig);

  auto pose = std::make_shared<PoseTrackData>();
  pose->frames_per_second = 29.97;
  for (int i = 0; i < 5; ++i) {
    pose->rotations.push_back(
        Eigen::Quaternionf(Eigen::AngleAxisf(0.1f * i, Eigen::Vector3f(1, 0, 0))));
    pose->translations.push_back(Eigen::Vector3f(0.01f * i, 0.f, -0.002f * i));
  }
  f.pose = s.add("Head motion", std::shared_ptr<const PoseTrackData>(pose));
  f.loose = s.add("Empty mesh slot", Payload(std::shared_ptr<const MeshData>()));

  s.set_visible(f.guides, false);
  s.set_visible(f.pose, false);
  s.set_selected(f.hair, true);
  s.set_selected(f.layer, true);
}

void expect_same_strands(const StrandSetData& a, const StrandSetData& b) {
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.offsets, b.offsets);
  EXPECT_EQ(a.root_normals, b.root_normals);
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.thickness, b.thickness);
}

std::vector<int> face_vertices(const TriMesh& m) {
  std::vector<int> out;
  for (auto f : m.faces())
    for (auto v : m.fv_range(f)) out.push_back(v.idx());
  return out;
}

void expect_same_payload(const Node& x, const Node& y) {
  ASSERT_EQ(x.payload.index(), y.payload.index());
  switch (x.kind) {
    case NodeKind::Group:
      break;
    case NodeKind::Mesh: {
      auto a = x.as<MeshData>(), b = y.as<MeshData>();
      ASSERT_EQ(a == nullptr, b == nullptr);
      if (!a) break;
      ASSERT_EQ(a->mesh.n_vertices(), b->mesh.n_vertices());
      ASSERT_EQ(a->mesh.n_faces(), b->mesh.n_faces());
      for (auto v : a->mesh.vertices()) {
        const OpenMesh::VertexHandle w(v.idx());
        EXPECT_EQ(a->mesh.point(v), b->mesh.point(w));
        EXPECT_EQ(a->mesh.normal(v), b->mesh.normal(w));
      }
      for (auto f : a->mesh.faces())
        EXPECT_EQ(a->mesh.normal(f), b->mesh.normal(OpenMesh::FaceHandle(f.idx())));
      EXPECT_EQ(face_vertices(a->mesh), face_vertices(b->mesh));
      EXPECT_EQ(a->labels, b->labels);
      EXPECT_EQ(a->source_path, b->source_path);
      break;
    }
    case NodeKind::StrandSet: {
      auto a = x.as<StrandSetData>(), b = y.as<StrandSetData>();
      ASSERT_EQ(a == nullptr, b == nullptr);
      if (a) expect_same_strands(*a, *b);
      break;
    }
    case NodeKind::GuideSet: {
      auto a = x.as<GuideSetData>(), b = y.as<GuideSetData>();
      ASSERT_EQ(a == nullptr, b == nullptr);
      if (!a) break;
      expect_same_strands(a->curves, b->curves);
      EXPECT_EQ(a->mesh, b->mesh);
      EXPECT_EQ(a->root_faces, b->root_faces);
      EXPECT_EQ(a->root_barycentric, b->root_barycentric);
      EXPECT_EQ(a->guide_colors, b->guide_colors);
      break;
    }
    case NodeKind::CameraRig: {
      auto a = x.as<CameraRigData>(), b = y.as<CameraRigData>();
      ASSERT_EQ(a == nullptr, b == nullptr);
      if (!a) break;
      ASSERT_EQ(a->cameras.size(), b->cameras.size());
      for (std::size_t i = 0; i < a->cameras.size(); ++i) {
        const Camera &p = a->cameras[i], &q = b->cameras[i];
        EXPECT_EQ(p.name, q.name);
        EXPECT_EQ(p.model, q.model);
        EXPECT_EQ(p.width, q.width);
        EXPECT_EQ(p.height, q.height);
        EXPECT_EQ(p.fx, q.fx);
        EXPECT_EQ(p.fy, q.fy);
        EXPECT_EQ(p.cx, q.cx);
        EXPECT_EQ(p.cy, q.cy);
        EXPECT_EQ(p.distortion, q.distortion);
        EXPECT_EQ(p.rotation.coeffs(), q.rotation.coeffs());
        EXPECT_EQ(p.translation, q.translation);
        EXPECT_EQ(p.image_path, q.image_path);
        EXPECT_EQ(p.mask_path, q.mask_path);
      }
      break;
    }
    case NodeKind::ImageLayer: {
      auto a = x.as<ImageLayerData>(), b = y.as<ImageLayerData>();
      ASSERT_EQ(a == nullptr, b == nullptr);
      if (!a) break;
      EXPECT_EQ(a->semantic, b->semantic);
      EXPECT_EQ(a->camera_index, b->camera_index);
      EXPECT_EQ(a->width, b->width);
      EXPECT_EQ(a->height, b->height);
      EXPECT_EQ(a->channels, b->channels);
      EXPECT_EQ(a->pixels, b->pixels);
      EXPECT_EQ(a->source_path, b->source_path);
      break;
    }
    case NodeKind::PoseTrack: {
      auto a = x.as<PoseTrackData>(), b = y.as<PoseTrackData>();
      ASSERT_EQ(a == nullptr, b == nullptr);
      if (!a) break;
      EXPECT_EQ(a->frames_per_second, b->frames_per_second);
      ASSERT_EQ(a->frame_count(), b->frame_count());
      for (std::size_t i = 0; i < a->frame_count(); ++i) {
        EXPECT_EQ(a->rotations[i].coeffs(), b->rotations[i].coeffs());
        EXPECT_EQ(a->translations[i], b->translations[i]);
      }
      break;
    }
  }
}

void expect_same_scene(const Scene& a, const Scene& b) {
  ASSERT_EQ(a.order(), b.order());
  for (NodeId id : a.order()) {
    SCOPED_TRACE("node " + std::to_string(id));
    const Node& x = *a.find(id);
    const Node& y = *b.find(id);
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_TRUE(x.local == y.local);
    EXPECT_EQ(x.visible, y.visible);
    EXPECT_EQ(x.selected, y.selected);
    expect_same_payload(x, y);
  }
}

// A scene used to check that failed loads leave the destination untouched.
struct Sentinel {
  Scene scene;
  std::uint64_t version = 0;
  Sentinel() {
    scene.add("keep me", Payload());
    scene.add("and me", std::shared_ptr<const StrandSetData>(
                            std::make_shared<StrandSetData>(StrandSetData::uniform(2, 3))));
    version = scene.version();
  }
  void expect_unchanged() const {
    EXPECT_EQ(scene.version(), version);
    ASSERT_EQ(scene.size(), 2u);
    EXPECT_EQ(scene.find(scene.order()[0])->name, "keep me");
  }
};

// The container split into its parts, so tests can forge files with valid checksums.
struct Container {
  std::vector<std::uint8_t> header, data;
  json manifest;
};

Container split(const std::vector<std::uint8_t>& file) {
  Container c;
  std::uint64_t manifest_offset, manifest_size;
  const std::uint8_t* trailer = file.data() + file.size() - 40;
  std::memcpy(&manifest_offset, trailer, 8);
  std::memcpy(&manifest_size, trailer + 8, 8);
  c.header.assign(file.begin(), file.begin() + 16);
  c.data.assign(file.begin() + 16, file.begin() + static_cast<std::ptrdiff_t>(manifest_offset));
  c.manifest =
      json::parse(file.begin() + static_cast<std::ptrdiff_t>(manifest_offset),
                  file.begin() + static_cast<std::ptrdiff_t>(manifest_offset + manifest_size));
  return c;
}

std::vector<std::uint8_t> join(const Container& c) {
  std::vector<std::uint8_t> file = c.header;
  file.insert(file.end(), c.data.begin(), c.data.end());
  const std::uint64_t manifest_offset = file.size();
  const std::string text = c.manifest.dump();
  file.insert(file.end(), text.begin(), text.end());
  std::uint8_t trailer[40] = {};
  const std::uint64_t size = text.size(), total = file.size() + 40;
  const std::uint32_t crc =
      crc32({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
  std::memcpy(trailer, &manifest_offset, 8);
  std::memcpy(trailer + 8, &size, 8);
  std::memcpy(trailer + 16, &total, 8);
  std::memcpy(trailer + 24, &crc, 4);
  std::memcpy(trailer + 32, "SSPREND\n", 8);
  file.insert(file.end(), trailer, trailer + 40);
  return file;
}

// Re-computes the checksum of blob `index` after a test edited its bytes in c.data.
void reseal_blob(Container& c, std::size_t index) {
  json& b = c.manifest["blobs"][index];
  const std::size_t offset = b["offset"].get<std::size_t>() - 16, size = b["size"];
  b["crc32"] = crc32({c.data.data() + offset, size});
}

json& node_json(Container& c, const std::string& name) {
  for (json& n : c.manifest["nodes"])
    if (n["name"] == name) return n;
  throw std::runtime_error("no node " + name);
}

std::string load_error(const fs::path& path) {
  Scene scene;
  try {
    load_project(path, scene);
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_EQ(scene.size(), 0u);
    return e.what();
  }
  ADD_FAILURE() << "loading " << path << " did not fail";
  return "";
}

}  // namespace

TEST(Crc32, MatchesTheStandardCheckValue) {
  const char* text = "123456789";
  const auto* p = reinterpret_cast<const std::uint8_t*>(text);
  EXPECT_EQ(crc32({p, 9}), 0xCBF43926u);
  EXPECT_EQ(crc32({p + 4, 5}, crc32({p, 4})), 0xCBF43926u);
  EXPECT_EQ(crc32({}), 0u);
  std::vector<std::uint8_t> zeros(1000, 0);
  EXPECT_NE(crc32(zeros), crc32({zeros.data(), 999}));
}

TEST(ProjectFile, RoundTripsEveryNodeKind) {
  const fs::path dir = test::fresh_output_dir("project_file", "round_trip");
  FullScene f;
  build_full_scene(f);
  const fs::path path = dir / "scene.ssproj";
  const json studio = {{"workspace", "groom"}, {"view", {{"distance", 0.75}, {"yaw", -0.5}}}};
  save_project(f.scene, path, studio);

  Scene loaded;
  loaded.add("old node", Payload());
  const json back = load_project(path, loaded);
  EXPECT_EQ(back, studio);
  expect_same_scene(f.scene, loaded);
  EXPECT_GE(loaded.next_id(), f.scene.next_id());
  // References by id survive: the guides still point at the loaded mesh.
  const auto guides = loaded.find(f.guides)->as<GuideSetData>();
  ASSERT_TRUE(guides);
  ASSERT_TRUE(loaded.contains(guides->mesh));
  EXPECT_EQ(loaded.find(guides->mesh)->kind, NodeKind::Mesh);
  EXPECT_EQ(loaded.children(f.group).size(), 3u);
  EXPECT_EQ(loaded.selection(), (std::vector<NodeId>{f.hair, f.layer}));

  // Saving the loaded scene again produces the same bytes: nothing is lost or reordered.
  const fs::path again = dir / "again.ssproj";
  save_project(loaded, again, back);
  EXPECT_EQ(slurp(path), slurp(again));
  EXPECT_EQ(count_temporaries(dir), 0u);
}

TEST(ProjectFile, EmptySceneAndMissingStudioSection) {
  const fs::path dir = test::fresh_output_dir("project_file", "empty");
  Scene empty;
  save_project(empty, dir / "empty.ssproj");
  Scene loaded;
  const json studio = load_project(dir / "empty.ssproj", loaded);
  EXPECT_TRUE(studio.is_object());
  EXPECT_TRUE(studio.empty());
  EXPECT_EQ(loaded.size(), 0u);
}

TEST(ProjectFile, ReportsProgressUpToTheFileSize) {
  const fs::path dir = test::fresh_output_dir("project_file", "progress");
  Scene s;
  s.add("Hair", std::shared_ptr<const StrandSetData>(
                    std::make_shared<StrandSetData>(StrandSetData::uniform(3000, 100))));
  std::vector<std::pair<std::size_t, std::size_t>> calls;
  ProjectSaveOptions options;
  options.on_progress = [&](std::size_t done, std::size_t total) {
    calls.emplace_back(done, total);
  };
  save_project(s, dir / "p.ssproj", options);
  ASSERT_GE(calls.size(), 3u);
  const std::size_t size = fs::file_size(dir / "p.ssproj");
  for (std::size_t i = 0; i < calls.size(); ++i) {
    EXPECT_EQ(calls[i].second, size);
    if (i > 0) {
      EXPECT_GE(calls[i].first, calls[i - 1].first);
    }
  }
  EXPECT_EQ(calls.back().first, size);
}

TEST(ProjectFile, TruncatedFilesAreRejectedAndLeaveTheSceneUnchanged) {
  const fs::path dir = test::fresh_output_dir("project_file", "truncated");
  FullScene f;
  build_full_scene(f);
  const fs::path good = dir / "good.ssproj";
  save_project(f.scene, good);
  const std::vector<std::uint8_t> bytes = slurp(good);
  const fs::path cut = dir / "cut.ssproj";
  std::vector<std::size_t> cuts;
  const std::size_t k = std::max<std::size_t>(1, bytes.size() / 400);
  for (std::size_t n = 0; n < bytes.size(); n += k) cuts.push_back(n);
  for (std::size_t n = bytes.size() - 64; n < bytes.size(); ++n) cuts.push_back(n);
  for (std::size_t n : cuts) {
    SCOPED_TRACE("cut at " + std::to_string(n) + " of " + std::to_string(bytes.size()));
    spit(cut, {bytes.data(), n});
    Sentinel sentinel;
    EXPECT_THROW(load_project(cut, sentinel.scene), FileError);
    sentinel.expect_unchanged();
  }
  EXPECT_NE(load_error(cut).find("truncated"), std::string::npos);
}

TEST(ProjectFile, FlippedBytesFailTheChecks) {
  const fs::path dir = test::fresh_output_dir("project_file", "flipped");
  FullScene f;
  build_full_scene(f);
  const fs::path good = dir / "good.ssproj";
  save_project(f.scene, good);
  const std::vector<std::uint8_t> bytes = slurp(good);
  const fs::path bad = dir / "bad.ssproj";
  std::vector<std::size_t> where;
  for (std::size_t i = 0; i < 16; ++i) where.push_back(i);                            // header
  for (std::size_t i = bytes.size() - 40; i < bytes.size(); ++i) where.push_back(i);  // trailer
  const std::size_t k = std::max<std::size_t>(1, bytes.size() / 500);
  for (std::size_t i = 16; i < bytes.size() - 40; i += k) where.push_back(i);
  for (std::size_t i : where) {
    SCOPED_TRACE("byte " + std::to_string(i));
    std::vector<std::uint8_t> copy = bytes;
    copy[i] ^= 0x10;
    spit(bad, copy);
    Sentinel sentinel;
    EXPECT_THROW(load_project(bad, sentinel.scene), FileError);
    sentinel.expect_unchanged();
  }
  // A flipped bit inside the first blob is reported as a checksum failure at its offset.
  std::vector<std::uint8_t> copy = bytes;
  copy[20] ^= 0x01;
  spit(bad, copy);
  const std::string message = load_error(bad);
  EXPECT_NE(message.find("checksum"), std::string::npos) << message;
  EXPECT_NE(message.find(bad.string() + "@16"), std::string::npos) << message;
}

TEST(ProjectFile, ForgedManifestsAreValidated) {
  const fs::path dir = test::fresh_output_dir("project_file", "forged");
  FullScene f;
  build_full_scene(f);
  const fs::path good = dir / "good.ssproj";
  save_project(f.scene, good);
  const Container base = split(slurp(good));
  const fs::path bad = dir / "bad.ssproj";
  {
    // The splitting helpers reproduce a loadable file.
    spit(bad, join(base));
    Scene s;
    load_project(bad, s);
    expect_same_scene(f.scene, s);
  }
  auto expect_error = [&](const Container& c, const std::string& needle) {
    spit(bad, join(c));
    const std::string message = load_error(bad);
    EXPECT_NE(message.find(needle), std::string::npos) << message;
  };
  {
    Container c = base;  // a face index beyond the vertex count
    const std::size_t blob = node_json(c, "Head")["payload"]["faces"];
    const std::size_t offset = c.manifest["blobs"][blob]["offset"].get<std::size_t>() - 16;
    const std::uint32_t huge = 1000;
    std::memcpy(c.data.data() + offset + 4, &huge, 4);
    reseal_blob(c, blob);
    expect_error(c, "refers to vertex 1000");
  }
  {
    Container c = base;  // strand offsets that decrease
    const std::size_t blob = node_json(c, "Hair")["payload"]["offsets"];
    const std::size_t offset = c.manifest["blobs"][blob]["offset"].get<std::size_t>() - 16;
    const std::uint32_t big = 100000;
    std::memcpy(c.data.data() + offset + 8, &big, 4);
    reseal_blob(c, blob);
    expect_error(c, "offsets decrease");
  }
  {
    Container c = base;  // a NaN strand position
    const std::size_t blob = node_json(c, "Hair")["payload"]["positions"];
    const std::size_t offset = c.manifest["blobs"][blob]["offset"].get<std::size_t>() - 16;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(c.data.data() + offset + 12, &nan, 4);
    reseal_blob(c, blob);
    expect_error(c, "non-finite");
  }
  {
    Container c = base;  // a blob claiming far more bytes than the file has
    c.manifest["blobs"][0]["size"] = 1ull << 40;
    expect_error(c, "outside the data section");
  }
  {
    Container c = base;  // two arrays backed by the same bytes
    node_json(c, "Hair")["payload"]["colors"] = node_json(c, "Hair")["payload"]["positions"];
    expect_error(c, "reuses blob");
  }
  {
    Container c = base;  // an array of the wrong element type
    node_json(c, "Hair")["payload"]["offsets"] = node_json(c, "Hair")["payload"]["thickness"];
    expect_error(c, "holds f32, expected u32");
  }
  {
    Container c = base;  // a parent that does not precede its child
    node_json(c, "Head group")["parent"] = f.pose;
    expect_error(c, "is not an earlier node");
  }
  {
    Container c = base;
    node_json(c, "Hair")["id"] = f.mesh;
    expect_error(c, "repeats node id");
  }
  {
    Container c = base;
    node_json(c, "Hair")["kind"] = "Spaceship";
    expect_error(c, "unknown kind");
  }
  {
    Container c = base;
    node_json(c, "Hair")["transform"]["scale"][1] = 1e39;
    expect_error(c, "float range");
  }
  {
    Container c = base;
    node_json(c, "Cameras")["payload"]["cameras"][1]["model"] = "FISHEYE_9000";
    expect_error(c, "unknown camera model");
  }
  {
    Container c = base;
    node_json(c, "Orientation cam_001")["payload"]["width"] = 9;
    expect_error(c, "needs 108");
  }
  {
    Container c = base;
    c.manifest["version"] = 99;
    expect_error(c, "not supported");
  }
  {
    Container c = base;
    c.manifest["next_id"] = 1;
    expect_error(c, "next_id");
  }
  {
    Container c = base;  // bytes in the data section that no blob accounts for
    c.data.insert(c.data.end(), 8, 0);
    expect_error(c, "not covered by any blob");
  }
  {
    Container c = base;
    c.header[8] = 2;  // a newer container version
    expect_error(c, "format version 2 is not supported");
  }
}

TEST(ProjectFile, RefusesToSaveInconsistentData) {
  const fs::path dir = test::fresh_output_dir("project_file", "refuse");
  Scene s;
  auto broken = std::make_shared<StrandSetData>(StrandSetData::uniform(4, 5));
  broken->colors = PointMatrix::Zero(3, 3);  // not one per point
  s.add("Broken hair", std::shared_ptr<const StrandSetData>(broken));
  try {
    save_project(s, dir / "x.ssproj");
    ADD_FAILURE() << "saved an inconsistent strand set";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("Broken hair"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "x.ssproj"));
  EXPECT_EQ(count_temporaries(dir), 0u);

  Scene t;
  auto layer = std::make_shared<ImageLayerData>();
  layer->width = 4;
  layer->height = 4;
  layer->channels = 1;
  layer->pixels.resize(15);
  t.add("Short image", std::shared_ptr<const ImageLayerData>(layer));
  EXPECT_THROW(save_project(t, dir / "y.ssproj"), FileError);
  EXPECT_FALSE(fs::exists(dir / "y.ssproj"));
}

TEST(ProjectFile, UnwritableDestinationsThrowAndWriteNothing) {
  const fs::path dir = test::fresh_output_dir("project_file", "unwritable");
  FullScene f;
  build_full_scene(f);
  // A parent that is a regular file, and a parent that does not exist.
  spit(dir / "plain_file", std::vector<std::uint8_t>{1, 2, 3});
  EXPECT_THROW(save_project(f.scene, dir / "plain_file" / "p.ssproj"), FileError);
  EXPECT_THROW(save_project(f.scene, dir / "missing" / "p.ssproj"), FileError);
  // The target is a directory: the rename fails after the temporary was written.
  fs::create_directories(dir / "is_a_dir.ssproj");
  EXPECT_THROW(save_project(f.scene, dir / "is_a_dir.ssproj"), FileError);
  EXPECT_TRUE(fs::is_directory(dir / "is_a_dir.ssproj"));
  EXPECT_EQ(count_temporaries(dir), 0u);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 2);
}

TEST(ProjectFile, ReadOnlyDirectoryThrowsAndWritesNothing) {
  FullScene f;
  build_full_scene(f);
  // Meaningless for root, who may write anyway.
  const fs::path ro = test::fresh_output_dir("project_file", "read_only");
  fs::create_directories(ro);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  if (::access(ro.c_str(), W_OK) == 0) {
    fs::permissions(ro, fs::perms::owner_all);
    GTEST_SKIP() << "running with permission to write read-only directories";
  }
  EXPECT_THROW(save_project(f.scene, ro / "p.ssproj"), FileError);
  EXPECT_TRUE(fs::is_empty(ro));
  fs::permissions(ro, fs::perms::owner_all);
}

TEST(ProjectFile, MissingAndForeignFiles) {
  const fs::path dir = test::fresh_output_dir("project_file", "foreign");
  const std::string missing = load_error(dir / "nope.ssproj");
  EXPECT_NE(missing.find("cannot open"), std::string::npos) << missing;
  spit(dir / "text.ssproj", std::vector<std::uint8_t>(100, 'a'));
  EXPECT_NE(load_error(dir / "text.ssproj").find("not a Strand Studio project"), std::string::npos);
  EXPECT_NE(load_error(dir).find("not a regular file"), std::string::npos);
  // A named pipe must not block the load.
  ASSERT_EQ(::mkfifo((dir / "pipe.ssproj").c_str(), 0600), 0);
  EXPECT_NE(load_error(dir / "pipe.ssproj").find("not a regular file"), std::string::npos);
}

TEST(ProjectFile, KilledSaveKeepsThePreviousProject) {
  const fs::path dir = test::fresh_output_dir("project_file", "killed");
  const fs::path path = dir / "scene.ssproj";
  FullScene small;
  build_full_scene(small);
  save_project(small.scene, path, json{{"generation", 1}});
  const std::vector<std::uint8_t> before = slurp(path);

  Scene big;
  auto hair = std::make_shared<StrandSetData>(StrandSetData::uniform(10000, 100));
  hair->positions.setRandom();
  big.add("Big hair", std::shared_ptr<const StrandSetData>(hair));

  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ProjectSaveOptions options;
    options.on_progress = [](std::size_t done, std::size_t total) {
      if (2 * done >= total) ::raise(SIGKILL);
    };
    try {
      save_project(big, path, json{{"generation", 2}}, options);
    } catch (...) {
      ::_exit(2);
    }
    ::_exit(0);  // reaching here means the save was never interrupted
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "child exited with " << WEXITSTATUS(status);
  EXPECT_EQ(WTERMSIG(status), SIGKILL);

  // The previous project is intact; the half-written temporary sits beside it, unused.
  EXPECT_EQ(slurp(path), before);
  EXPECT_EQ(count_temporaries(dir), 1u);
  Scene loaded;
  EXPECT_EQ(load_project(path, loaded), (json{{"generation", 1}}));
  expect_same_scene(small.scene, loaded);

  // The next save replaces the project and removes the dead writer's temporary.
  save_project(big, path);
  EXPECT_EQ(count_temporaries(dir), 0u);
  Scene reloaded;
  load_project(path, reloaded);
  expect_same_scene(big, reloaded);
}

TEST(ProjectFile, TenThousandStrandsSaveAndLoadQuickly) {
  const fs::path dir = test::fresh_output_dir("project_file", "speed");
  Scene s;
  auto hair = std::make_shared<StrandSetData>(StrandSetData::uniform(10000, 100));
  hair->positions.setRandom();
  s.add("Hair", std::shared_ptr<const StrandSetData>(hair));
  const fs::path path = dir / "hair.ssproj";
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  save_project(s, path);
  const auto t1 = Clock::now();
  Scene loaded;
  load_project(path, loaded);
  const auto t2 = Clock::now();
  const double save_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  const double load_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  std::printf("10k x 100 strands (%.1f MB): save %.1f ms, load %.1f ms\n",
              fs::file_size(path) / 1e6, save_ms, load_ms);
  EXPECT_EQ(loaded.find(loaded.order()[0])->as<StrandSetData>()->positions, hair->positions);
  // Loose bounds that catch an accidental per-element I/O path, not machine noise.
  EXPECT_LT(save_ms, 3000.0);
  EXPECT_LT(load_ms, 3000.0);
}

}  // namespace ss
