// Tests of importing files: every format inspected and loaded with the right counts, units and
// up axis (guessed and overridden), .ply / .obj / .glb told apart by content, guides bound to a
// mesh, and bad input refused with the file and the problem named.
#include "core/io/scene_import.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/gltf_export.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/strand_file.hpp"
#include "core/synthetic/head_mesh.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <string>

namespace ss {
namespace {

namespace fs = std::filesystem;

fs::path out(const std::string& name) {
  return test::output_dir("scene_import") / name;
}

const MeshData& head() {
  static const MeshData m = [] {
    synthetic::HeadParams p;
    p.resolution = 16;
    return synthetic::make_head_bust(p);
  }();
  return m;
}

// The head with every point mapped by f (units or axes of another tool).
MeshData head_mapped(const std::function<TriMesh::Point(const TriMesh::Point&)>& f) {
  MeshData m = head();
  for (const auto v : m.mesh.vertices()) m.mesh.set_point(v, f(m.mesh.point(v)));
  m.update_normals();
  return m;
}

// Two strands of 100 points on the scalp side of the head, in metres.
StrandSetData two_strands(float scale = 1.f) {
  std::vector<std::vector<Eigen::Vector3f>> lines(2);
  for (int s = 0; s < 2; ++s)
    for (int i = 0; i < 100; ++i)
      lines[static_cast<std::size_t>(s)].push_back(
          scale * Eigen::Vector3f(0.05f * s, 0.1f - 0.002f * i, 0.02f));
  return StrandSetData::from_polylines(lines);
}

std::string import_error(const fs::path& path, const ImportOptions& options = {}) {
  try {
    load_import(path, options);
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

// Largest distance between the corners of the two meshes' bounding boxes (welded meshes number
// their vertices differently).
float box_difference(const MeshData& a, const MeshData& b) {
  Eigen::AlignedBox3f ba, bb;
  for (const auto v : a.mesh.vertices()) ba.extend(Eigen::Vector3f(a.mesh.point(v).data()));
  for (const auto v : b.mesh.vertices()) bb.extend(Eigen::Vector3f(b.mesh.point(v).data()));
  return std::max((ba.min() - bb.min()).norm(), (ba.max() - bb.max()).norm());
}

float max_abs_difference(const MeshData& a, const MeshData& b) {
  float d = 0;
  for (const auto v : a.mesh.vertices())
    d = std::max(d, (a.mesh.point(v) - b.mesh.point(v)).norm());
  return d;
}

TEST(SceneImport, MillimetrePlyMeshIsScaledToMetres) {
  write_mesh_file(out("head_mm.ply"), head_mapped([](const auto& p) { return p * 1000.f; }));
  const ImportPreview p = inspect_import(out("head_mm.ply"));
  EXPECT_EQ(p.detected, ImportKind::Mesh);
  EXPECT_EQ(p.vertices, head().mesh.n_vertices());
  EXPECT_EQ(p.triangles, head().mesh.n_faces());
  EXPECT_FLOAT_EQ(p.guess.scale, 0.001f);
  EXPECT_NE(p.guess.units_note.find("millimetres"), std::string::npos);
  EXPECT_EQ(p.guess.up, 'y');
  EXPECT_FALSE(p.labels.empty());  // the head bust carries scalp / face / body labels
  const ImportResult r = load_import(out("head_mm.ply"), {});
  ASSERT_TRUE(r.mesh);
  EXPECT_LT(max_abs_difference(*r.mesh, head()), 1e-5f);
  EXPECT_TRUE(r.mesh->has_labels());
}

TEST(SceneImport, ZUpCentimetreStlIsRotatedAndScaled) {
  // y up to z up: (x, y, z) -> (x, -z, y); centimetres.
  MeshData z_up =
      head_mapped([](const auto& p) { return TriMesh::Point(p[0], -p[2], p[1]) * 100.f; });
  write_mesh_file(out("head_cm.obj"), z_up);
  // The same mesh as STL: triangles of the OBJ's corners.
  std::string stl = "solid head\n";
  for (const auto f : z_up.mesh.faces()) {
    stl += "facet normal 0 0 0\nouter loop\n";
    for (const auto v : z_up.mesh.fv_range(f)) {
      const auto& q = z_up.mesh.point(v);
      char line[128];
      std::snprintf(line, sizeof line, "vertex %.9g %.9g %.9g\n", q[0], q[1], q[2]);
      stl += line;
    }
    stl += "endloop\nendfacet\n";
  }
  write_file_atomic(out("head_cm.stl"), stl + "endsolid\n");
  for (const char* name : {"head_cm.obj", "head_cm.stl"}) {
    const ImportPreview p = inspect_import(out(name));
    EXPECT_EQ(p.guess.up, 'z') << name << ": " << p.guess.up_note;
    EXPECT_FLOAT_EQ(p.guess.scale, 0.01f) << name;
    const ImportResult r = load_import(out(name), {});
    ASSERT_TRUE(r.mesh);
    EXPECT_EQ(r.mesh->mesh.n_faces(), head().mesh.n_faces()) << name;
    EXPECT_LT(box_difference(*r.mesh, head()), 1e-5f) << name;
  }
  ImportOptions given;
  given.scale = 0.01f;
  given.up = 'y';
  const ImportResult as_told = load_import(out("head_cm.obj"), given);
  EXPECT_TRUE(as_told.guess.note.empty());
  EXPECT_NEAR(as_told.mesh->mesh.point(TriMesh::VertexHandle(0))[1],
              z_up.mesh.point(TriMesh::VertexHandle(0))[1] * 0.01f, 1e-6f);
}

TEST(SceneImport, StrandFormatsReadAsStrands) {
  write_strands(out("hair.hair"), two_strands());
  write_strands(out("hair.obj"), two_strands(100.f));  // centimetres
  write_strands(out("hair.data"), two_strands());
  for (const char* name : {"hair.hair", "hair.obj", "hair.data"}) {
    const ImportPreview p = inspect_import(out(name));
    EXPECT_EQ(p.detected, ImportKind::Strands) << name;
    EXPECT_EQ(p.strands, 2u) << name;
    EXPECT_EQ(p.points, 200u) << name;
    const ImportResult r = load_import(out(name), {});
    ASSERT_TRUE(r.strands) << name;
    EXPECT_NEAR(r.strands->positions(199, 0), 0.05f, 1e-5f) << name;
  }
}

TEST(SceneImport, PointOnlyPlyIsNeuralHaircutStrands) {
  // A vertex element with x, y, z only: every 100 points are one strand.
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 200\nproperty float x\nproperty float "
      "y\nproperty float z\nend_header\n";
  const StrandSetData s = two_strands();
  for (Eigen::Index i = 0; i < s.positions.rows(); ++i)
    ply += std::to_string(s.positions(i, 0)) + " " + std::to_string(s.positions(i, 1)) + " " +
           std::to_string(s.positions(i, 2)) + "\n";
  write_file_atomic(out("neural.ply"), ply);
  const ImportPreview p = inspect_import(out("neural.ply"));
  EXPECT_EQ(p.detected, ImportKind::Strands);
  EXPECT_EQ(p.strands, 2u);
  ImportOptions as_mesh;
  as_mesh.as = ImportKind::Mesh;
  const std::string e = import_error(out("neural.ply"), as_mesh);
  EXPECT_NE(e.find("neural.ply"), std::string::npos) << e;
  EXPECT_NE(e.find("no faces"), std::string::npos) << e;
}

TEST(SceneImport, GltfFromWriteGltfReimportsByContent) {
  Scene scene;
  scene.add("Head", std::make_shared<const MeshData>(head()));
  write_gltf(out("head.glb"), scene);
  Scene hair;
  hair.add("Hair", std::make_shared<const StrandSetData>(two_strands()));
  write_gltf(out("hair.gltf"), hair);
  const ImportPreview mesh = inspect_import(out("head.glb"));
  EXPECT_EQ(mesh.detected, ImportKind::Mesh);
  EXPECT_EQ(mesh.triangles, head().mesh.n_faces());
  EXPECT_NE(mesh.guess.up_note.find("glTF"), std::string::npos);
  const ImportPreview strands = inspect_import(out("hair.gltf"));
  EXPECT_EQ(strands.detected, ImportKind::Strands);
  EXPECT_EQ(strands.points, 200u);
  const ImportResult r = load_import(out("hair.gltf"), {});
  ASSERT_TRUE(r.strands);
  EXPECT_TRUE(r.strands->positions.isApprox(two_strands().positions));
}

TEST(SceneImport, GuidesBindToTheMeshUnderTheirRoots) {
  // Roots on three head vertices, and one 10 cm off the surface.
  std::vector<std::vector<Eigen::Vector3f>> lines;
  for (int v : {0, 10, 20}) {
    const auto& q = head().mesh.point(TriMesh::VertexHandle(v));
    const Eigen::Vector3f root(q[0], q[1], q[2]);
    lines.push_back({root, root + Eigen::Vector3f(0, -0.05f, 0)});
  }
  lines.push_back({Eigen::Vector3f(0, 2, 0), Eigen::Vector3f(0, 1.9f, 0)});
  write_strands(out("guides.data"), StrandSetData::from_polylines(lines));
  ImportOptions options;
  options.as = ImportKind::Guides;
  options.scale = 1.f;
  options.up = 'y';
  EXPECT_NE(import_error(out("guides.data"), options).find("needs a mesh"), std::string::npos);
  options.bind_to = {{std::make_shared<const MeshData>(head()), Eigen::Matrix4f::Identity(), 42}};
  const ImportResult r = load_import(out("guides.data"), options);
  ASSERT_TRUE(r.guides);
  EXPECT_EQ(r.guides->mesh, 42u);
  EXPECT_EQ(r.unbound_roots, 1u);
  ASSERT_EQ(r.guides->root_faces.size(), 4u);
  for (int g = 0; g < 3; ++g) EXPECT_GE(r.guides->root_faces[static_cast<std::size_t>(g)], 0);
  EXPECT_EQ(r.guides->root_faces[3], -1);
  EXPECT_NE(r.summary.find("1 farther than the tolerance"), std::string::npos) << r.summary;
}

TEST(SceneImport, BadInputNamesTheFileAndTheProblem) {
  EXPECT_NE(import_error(out("missing.ply")).find("missing.ply"), std::string::npos);
  write_file_atomic(out("notes.txt"), std::string("hello"));
  EXPECT_NE(import_error(out("notes.txt")).find("cannot import '.txt'"), std::string::npos);
  write_file_atomic(out("nan.obj"), std::string("v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n"));
  const std::string nan = import_error(out("nan.obj"));
  EXPECT_NE(nan.find("nan.obj:2"), std::string::npos) << nan;
  write_file_atomic(out("points.obj"), std::string("v 0 0 0\nv 1 0 0\n"));
  EXPECT_NE(import_error(out("points.obj")).find("no faces"), std::string::npos);
  write_mesh_file(out("head_m.ply"), head());
  ImportOptions tiny;
  tiny.scale = 1e-4f;
  const std::string small = import_error(out("head_m.ply"), tiny);
  EXPECT_NE(small.find("head_m.ply"), std::string::npos) << small;
  EXPECT_NE(small.find("outside 1 mm .. 100 m"), std::string::npos) << small;
  write_mesh_file(out("head_km.ply"), head_mapped([](const auto& p) { return p * 1e6f; }));
  EXPECT_NE(import_error(out("head_km.ply")).find("wrong units"), std::string::npos);
  ImportOptions sideways;
  sideways.up = 'x';
  EXPECT_NE(import_error(out("head_m.ply"), sideways).find("'y' or 'z'"), std::string::npos);
}

TEST(SceneImport, ThirdPartySamplesImportAsMillimetreStrands) {
  const fs::path dir = test::thirdparty_dir() / "hairutil-samples";
  if (!fs::exists(dir / "Bangs_100.hair")) GTEST_SKIP() << dir << " is absent";
  for (const char* name : {"Bangs_100.hair", "Bangs_100.data", "Bangs_100.bin",
                           "Bangs_100_ascii.ply", "Bangs_100_binary.ply", "Curly_100.ply"}) {
    const ImportPreview p = inspect_import(dir / name);
    EXPECT_EQ(p.detected, ImportKind::Strands) << name;
    EXPECT_EQ(p.strands, 100u) << name;
    EXPECT_FLOAT_EQ(p.guess.scale, 0.001f) << name << ": " << p.guess.units_note;
    const ImportResult r = load_import(dir / name, {});
    ASSERT_TRUE(r.strands) << name;
    if (std::string(name).rfind("Bangs", 0) == 0) {
      EXPECT_EQ(r.strands->point_count(), 1165u) << name;
    }
  }
}

// Cut or scrambled files fail with a FileError naming the file, never anything worse.
TEST(SceneImport, DamagedFilesOnlyEverThrowFileError) {
  Scene scene;
  scene.add("Head", std::make_shared<const MeshData>(head()));
  scene.add("Hair", std::make_shared<const StrandSetData>(two_strands()));
  write_gltf(out("whole.glb"), scene);
  write_mesh_file(out("whole.ply"), head());
  for (const char* name : {"whole.glb", "whole.ply"}) {
    const std::vector<std::uint8_t> bytes = read_file_bytes(out(name));
    const std::string ext = fs::path(name).extension().string();
    for (std::size_t cut = 0; cut < bytes.size(); cut += 1 + bytes.size() / 97) {
      std::vector<std::uint8_t> damaged(bytes.begin(), bytes.begin() + static_cast<long>(cut));
      if (cut % 2 == 1)  // scramble a byte further in instead of cutting
        damaged = bytes, damaged[cut] ^= 0xA5;
      const fs::path path = out("damaged" + ext);
      write_file_atomic(path, std::span<const std::uint8_t>(damaged));
      try {
        load_import(path, {});
      } catch (const FileError& e) {
        EXPECT_NE(std::string(e.what()).find("damaged"), std::string::npos) << e.what();
      } catch (const std::exception& e) {
        ADD_FAILURE() << name << " at " << cut << ": not a FileError: " << e.what();
      }
    }
  }
}

}  // namespace
}  // namespace ss
