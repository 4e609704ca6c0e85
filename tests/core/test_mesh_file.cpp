// Tests of mesh files: PLY and OBJ round trips with labels, ASCII PLY and polygon faces, and
// clear errors for truncated, oversized, out-of-range, non-finite and non-manifold input.
#include "core/io/mesh_file.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/synthetic/head_mesh.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

namespace ss {
namespace {

namespace fs = std::filesystem;

const MeshData& head() {
  static const MeshData m = [] {
    synthetic::HeadParams p;
    p.resolution = 16;
    return synthetic::make_head_bust(p);
  }();
  return m;
}

void expect_same(const MeshData& a, const MeshData& b, bool labels) {
  ASSERT_EQ(a.mesh.n_vertices(), b.mesh.n_vertices());
  ASSERT_EQ(a.mesh.n_faces(), b.mesh.n_faces());
  for (const auto v : a.mesh.vertices()) ASSERT_EQ(a.mesh.point(v), b.mesh.point(v));
  for (const auto f : a.mesh.faces()) {
    auto ia = a.mesh.fv_range(f).begin();
    auto ib = b.mesh.fv_range(TriMesh::FaceHandle(f.idx())).begin();
    for (int k = 0; k < 3; ++k, ++ia, ++ib) ASSERT_EQ(ia->idx(), ib->idx());
  }
  if (labels) {
    EXPECT_EQ(a.labels, b.labels);
  }
}

std::string error_of(const fs::path& path) {
  try {
    read_mesh_file(path);
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

TEST(MeshFile, RoundTrips) {
  const fs::path dir = test::output_dir("mesh_file");
  write_mesh_file(dir / "head.ply", head());
  const MeshData ply = read_mesh_file(dir / "head.ply");
  expect_same(head(), ply, true);
  EXPECT_TRUE(ply.mesh.has_vertex_normals());
  write_mesh_file(dir / "head.OBJ", head());
  const MeshData obj = read_mesh_file(dir / "head.OBJ");
  expect_same(head(), obj, false);
  EXPECT_FALSE(obj.has_labels());
  EXPECT_TRUE(is_mesh_file("a.Ply"));
  EXPECT_TRUE(is_mesh_file("a.stl"));
  EXPECT_FALSE(is_mesh_write_file("a.stl"));
  EXPECT_FALSE(is_mesh_file("a.hair"));
}

TEST(MeshFile, AsciiPlyAndPolygons) {
  const fs::path dir = test::output_dir("mesh_file");
  write_file_atomic(
      dir / "quad.ply",
      std::string(
          "ply\nformat ascii 1.0\ncomment a square\nelement vertex 5\nproperty double x\n"
          "property double y\nproperty double z\nproperty int label\nproperty float quality\n"
          "element face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\n"
          "element extra 1\nproperty list uchar float junk\nend_header\n"
          "0 0 0 1 0.5\n1 0 0 1 0.5\n1 1 0 2 0.5\n0 1 0 2 0.5\n0.5 0.5 1 3 0\n"
          "4 0 1 2 3 7\n3 1 0 4 0\n2 1.5 2.5\n"));
  const MeshData m = read_mesh_file(dir / "quad.ply");
  EXPECT_EQ(m.mesh.n_vertices(), 5u);
  EXPECT_EQ(m.mesh.n_faces(), 3u);
  ASSERT_TRUE(m.has_labels());
  EXPECT_EQ(m.labels[2], 2);
  write_file_atomic(dir / "quad.obj", std::string("# square\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                                  "vn 0 0 1\nf 1//1 2//1 3//1 4//1\nf -4 -3 -3\n"));
  const MeshData o = read_mesh_file(dir / "quad.obj");
  EXPECT_EQ(o.mesh.n_faces(), 2u);  // the quad as two triangles; the repeated-vertex face dropped
}

TEST(MeshFile, ObjAndAsciiPlyWithLoneCarriageReturns) {
  // Line ends of classic Mac OS: lone CRs.
  const fs::path dir = test::output_dir("mesh_file");
  write_file_atomic(dir / "cr.obj",
                    std::string("# square\rv 0 0 0\rv 1 0 0\rv 1 1 0\rv 0 1 0\rf 1 2 3 4\r"));
  const MeshData o = read_mesh_file(dir / "cr.obj");
  EXPECT_EQ(o.mesh.n_vertices(), 4u);
  EXPECT_EQ(o.mesh.n_faces(), 2u);
  write_file_atomic(dir / "cr.ply",
                    std::string("ply\rformat ascii 1.0\relement vertex 3\rproperty float x\r"
                                "property float y\rproperty float z\relement face 1\r"
                                "property list uchar int vertex_indices\rend_header\r"
                                "0 0 0\r1 0 0\r0 1 0\r3 0 1 2\r"));
  const MeshData p = read_mesh_file(dir / "cr.ply");
  EXPECT_EQ(p.mesh.n_vertices(), 3u);
  EXPECT_EQ(p.mesh.n_faces(), 1u);
  write_file_atomic(dir / "cr_bad.obj", std::string("v 0 0 0\rv 1 0 0\rv 1 x 0\r"));
  EXPECT_NE(error_of(dir / "cr_bad.obj").find("cr_bad.obj:3:"), std::string::npos)
      << error_of(dir / "cr_bad.obj");
}

TEST(MeshFile, FacesWoundAgainstTheirNeighboursAreTurned) {
  // A tetrahedron, outward, with its first face written the other way round.
  const auto path = test::output_dir("mesh_file") / "flipped.obj";
  write_file_atomic(path,
                    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                    "f 1 2 3\nf 1 2 4\nf 2 3 4\nf 1 4 3\n");
  const MeshData m = read_mesh_file(path);
  ASSERT_EQ(m.mesh.n_faces(), 4u);
  // Every face's normal points away from the centroid.
  const TriMesh::Point centre(0.25f, 0.25f, 0.25f);
  for (const auto f : m.mesh.faces()) {
    TriMesh::Point c(0, 0, 0);
    for (const auto v : m.mesh.fv_range(f)) c += m.mesh.point(v) / 3.f;
    EXPECT_GT(OpenMesh::dot(m.mesh.normal(f), c - centre), 0.f);
  }
}

TEST(MeshFile, BadInputNamesTheFileAndPlace) {
  const fs::path dir = test::output_dir("mesh_file");
  write_mesh_file(dir / "good.ply", head());
  std::vector<std::uint8_t> bytes = read_file_bytes(dir / "good.ply");
  const auto write = [&](const std::string& name, const std::vector<std::uint8_t>& b) {
    write_file_atomic(dir / name, std::span<const std::uint8_t>(b));
    return dir / name;
  };
  {
    auto cut = bytes;
    cut.resize(cut.size() - 7);
    const std::string e = error_of(write("cut.ply", cut));
    EXPECT_NE(e.find("cut.ply@"), std::string::npos) << e;
    EXPECT_NE(e.find("ends"), std::string::npos) << e;
  }
  const auto text = [&](const std::string& name, const std::string& s) {
    write_file_atomic(dir / name, s);
    return dir / name;
  };
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  EXPECT_NE(
      error_of(text("range.ply", header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n")).find("range.ply:"),
      std::string::npos);
  // Indices are written as integers, whatever the property type.
  EXPECT_NE(error_of(text("neg.ply", header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 -2147483648\n"))
                .find(":13: face 0 refers to vertex -2147483648 of 3"),
            std::string::npos)
      << error_of(dir / "neg.ply");
  EXPECT_NE(error_of(text("frac.ply",
                          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                          "property float y\nproperty float z\nelement face 1\n"
                          "property list uchar float vertex_indices\nend_header\n"
                          "0 0 0\n1 0 0\n0 1 0\n3 0 1 1.5\n"))
                .find("face 0 has a vertex index 1.5 that is not a whole number"),
            std::string::npos)
      << error_of(dir / "frac.ply");
  EXPECT_EQ(error_of(text("ctl.obj", "v 0 0 0\nv 1 \x01\x02 0\n")),
            (dir / "ctl.obj").string() + ":2: vertex coordinate '\\x01\\x02' is not a number");
  EXPECT_NE(
      error_of(text("nan.ply", header + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n")).find("non-finite"),
      std::string::npos);
  EXPECT_NE(error_of(text("big.ply",
                          "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n"
                          "property float x\nproperty float y\nproperty float z\nend_header\n"))
                .find("does not fit"),
            std::string::npos);
  EXPECT_NE(
      error_of(text("be.ply", "ply\nformat binary_big_endian 1.0\nend_header\n")).find("be.ply:2"),
      std::string::npos);
  EXPECT_NE(error_of(text("label.ply",
                          "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                          "property float y\nproperty float z\nproperty int label\n"
                          "end_header\n0 0 0 300\n"))
                .find("label"),
            std::string::npos);
  // Three triangles on one edge: the studio's message only, none of OpenMesh's on stderr.
  testing::internal::CaptureStderr();
  EXPECT_NE(error_of(text("fan.obj",
                          "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\n"
                          "f 1 2 3\nf 2 1 4\nf 1 2 5\n"))
                .find("non-manifold"),
            std::string::npos);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_NE(error_of(text("obj.obj", "v 0 0 0\nf 1 2 3\n")).find("obj.obj:2"), std::string::npos);
  EXPECT_NE(error_of(dir / "missing.ply").find("missing.ply"), std::string::npos);
  EXPECT_NE(error_of(dir / "mesh.abc").find("extension"), std::string::npos);
  EXPECT_NE(error_of(text("no.ply", "hello\n")).find("not a PLY"), std::string::npos);
  EXPECT_NE(error_of(text("open.ply", "ply\nformat ascii 1.0\n")).find("end_header"),
            std::string::npos);
  EXPECT_THROW(write_mesh_file(dir / "x.stl", head()), FileError);
}

}  // namespace
}  // namespace ss
