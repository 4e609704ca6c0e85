// Tests of STL meshes: binary and ASCII tetrahedra welded into four vertices, binary files whose
// comment starts with "solid", and clear errors for truncated files and non-finite corners.
#include "core/io/stl_mesh.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/mesh_file.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace ss {
namespace {

namespace fs = std::filesystem;

const float kCorners[4][3] = {{0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}, {0, 0, 0.1f}};
const int kFaces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};

std::vector<std::uint8_t> binary_tetra(const char* comment = "binary tetra") {
  std::vector<std::uint8_t> out(84, 0);
  std::memcpy(out.data(), comment, std::strlen(comment));
  const std::uint32_t count = 4;
  std::memcpy(out.data() + 80, &count, 4);
  for (const auto& f : kFaces) {
    float record[12] = {0, 0, 1};
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 3; ++d) record[3 + 3 * c + d] = kCorners[f[c]][d];
    const auto* b = reinterpret_cast<const std::uint8_t*>(record);
    out.insert(out.end(), b, b + sizeof record);
    out.insert(out.end(), {0, 0});
  }
  return out;
}

std::string ascii_tetra() {
  std::string s = "solid tetra\n";
  for (const auto& f : kFaces) {
    s += "  facet normal 0 0 1\n    outer loop\n";
    for (int c = 0; c < 3; ++c)
      s += "      vertex " + std::to_string(kCorners[f[c]][0]) + " " +
           std::to_string(kCorners[f[c]][1]) + " " + std::to_string(kCorners[f[c]][2]) + "\n";
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid tetra\n";
}

std::string error_of(const std::vector<std::uint8_t>& bytes, const fs::path& name) {
  try {
    parse_stl(bytes, name);
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

TEST(StlMesh, BinaryCornersWeldIntoFourVertices) {
  const MeshSoup soup = parse_stl(binary_tetra(), "t.stl");
  EXPECT_EQ(soup.vertex_count(), 4u);
  EXPECT_EQ(soup.triangles.size(), 4u);
  const MeshData mesh = mesh_from_soup(soup, "t.stl");
  EXPECT_EQ(mesh.mesh.n_vertices(), 4u);
  EXPECT_EQ(mesh.mesh.n_faces(), 4u);
  for (const auto e : mesh.mesh.edges()) EXPECT_FALSE(mesh.mesh.is_boundary(e));
}

TEST(StlMesh, BinaryWhoseCommentSaysSolid) {
  EXPECT_EQ(parse_stl(binary_tetra("solid but binary"), "t.stl").triangles.size(), 4u);
}

TEST(StlMesh, AsciiReadsThroughMeshFile) {
  const fs::path path = test::output_dir("stl_mesh") / "tetra.STL";
  write_file_atomic(path, ascii_tetra());
  ASSERT_TRUE(is_mesh_file(path));
  const MeshData mesh = read_mesh_file(path);
  EXPECT_EQ(mesh.mesh.n_vertices(), 4u);
  EXPECT_EQ(mesh.mesh.n_faces(), 4u);
  EXPECT_TRUE(mesh.mesh.has_vertex_normals());
}

TEST(StlMesh, TruncatedBinaryNamesFileAndSize) {
  std::vector<std::uint8_t> bytes = binary_tetra();
  bytes.resize(bytes.size() - 30);
  const std::string e = error_of(bytes, "cut.stl");
  EXPECT_NE(e.find("cut.stl"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  EXPECT_NE(e.find("4 triangles"), std::string::npos) << e;
  bytes.resize(40);
  EXPECT_NE(error_of(bytes, "cut.stl").find("shorter than the 84-byte header"), std::string::npos);
}

TEST(StlMesh, NonFiniteCornerIsAnError) {
  std::vector<std::uint8_t> bytes = binary_tetra();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(bytes.data() + 84 + 50 + 12 + 4, &nan, 4);  // triangle 1, corner 0, y
  const std::string e = error_of(bytes, "nan.stl");
  EXPECT_NE(e.find("nan.stl@"), std::string::npos) << e;
  EXPECT_NE(e.find("triangle 1 has a non-finite coordinate"), std::string::npos) << e;
  std::string text = ascii_tetra();
  text.replace(text.find("vertex ") + 7, 8, "nan     ");
  const std::string a = error_of(std::vector<std::uint8_t>(text.begin(), text.end()), "nan.stl");
  EXPECT_NE(a.find("nan.stl:4"), std::string::npos) << a;
}

TEST(StlMesh, AsciiEndingInsideAFacet) {
  std::string text = ascii_tetra();
  text.resize(text.find("endloop"));
  const std::string e = error_of(std::vector<std::uint8_t>(text.begin(), text.end()), "a.stl");
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  EXPECT_NE(error_of({'s', 'o', 'l', 'i', 'd', '\n'}, "e.stl").find("no triangles"),
            std::string::npos);
}

}  // namespace
}  // namespace ss
