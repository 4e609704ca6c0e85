// Tests of glTF geometry import: files write_gltf writes read back (mesh and strands, node
// transforms applied), hand-made files with strided, short-indexed, non-indexed, sparse and
// LINE_STRIP primitives, and clear errors for bad GLB chunk lengths and missing primitives.
#include "core/io/gltf_import.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/gltf_export.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/strand_file.hpp"
#include "support/test_paths.hpp"
#include "support/tetra_scene.hpp"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cstring>

namespace ss {
namespace {

namespace fs = std::filesystem;

std::string error_of(const fs::path& path) {
  try {
    read_gltf_geometry(path);
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

TEST(GltfImport, WhatWriteGltfWritesReadsBack) {
  const fs::path dir = test::output_dir("gltf_import");
  for (const char* name : {"scene.glb", "scene.gltf"}) {
    write_gltf(dir / name, test::tetra_and_hair_scene());
    const GltfGeometry g = read_gltf_geometry(dir / name);
    EXPECT_EQ(g.triangles.triangles.size(), 4u) << name;
    ASSERT_EQ(g.strands.strand_count(), 2u) << name;
    EXPECT_EQ(g.strands.point_count(), 5u);
    // The Hair node's translation is applied.
    EXPECT_NEAR(g.strands.positions(1, 1), 0.9f, 1e-6f);
    EXPECT_NEAR(g.strands.positions(2, 2), 0.01f, 1e-6f);
    ASSERT_EQ(g.strands.colors.rows(), 5);
    EXPECT_NEAR(g.strands.colors(4, 0), 0.5f, 1e-6f);
    EXPECT_EQ(read_mesh_file(dir / name).mesh.n_faces(), 4u);
    StrandImportOptions as_stored;
    as_stored.scale = 1.f;
    EXPECT_EQ(read_strands(dir / name, as_stored).strand_count(), 2u);
  }
}

// A hand-made model: one buffer, views and accessors added as the test needs them.
struct ModelBuilder {
  tinygltf::Model m;
  ModelBuilder() {
    m.asset.version = "2.0";
    m.buffers.emplace_back();
    m.scenes.emplace_back();
    m.defaultScene = 0;
  }
  int view(const void* data, std::size_t bytes, std::size_t stride = 0) {
    auto& b = m.buffers[0].data;
    while (b.size() % 4) b.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = b.size();
    v.byteLength = bytes;
    v.byteStride = stride;
    b.resize(b.size() + bytes);
    std::memcpy(b.data() + v.byteOffset, data, bytes);
    m.bufferViews.push_back(v);
    return static_cast<int>(m.bufferViews.size() - 1);
  }
  int accessor(int view, int component, int type, std::size_t count, std::size_t offset = 0) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.byteOffset = offset;
    a.componentType = component;
    a.type = type;
    a.count = count;
    m.accessors.push_back(a);
    return static_cast<int>(m.accessors.size() - 1);
  }
  tinygltf::Node& node(int mode, std::map<std::string, int> attributes, int indices = -1) {
    tinygltf::Primitive p;
    p.mode = mode;
    p.attributes = std::move(attributes);
    p.indices = indices;
    tinygltf::Mesh mesh;
    mesh.primitives.push_back(p);
    m.meshes.push_back(mesh);
    tinygltf::Node n;
    n.mesh = static_cast<int>(m.meshes.size() - 1);
    m.nodes.push_back(n);
    m.scenes[0].nodes.push_back(static_cast<int>(m.nodes.size() - 1));
    return m.nodes.back();
  }
  fs::path write(const std::string& name) {
    const fs::path path = test::output_dir("gltf_import") / name;
    tinygltf::TinyGLTF w;
    EXPECT_TRUE(w.WriteGltfSceneToFile(&m, path.string(), true, true, true, false));
    return path;
  }
};

TEST(GltfImport, StridedShortIndicesAndNodeTransform) {
  ModelBuilder b;
  // Interleaved position + normal (stride 24), three corners.
  const float interleaved[18] = {0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 1};
  const int v = b.view(interleaved, sizeof interleaved, 24);
  const int pos = b.accessor(v, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 3);
  const std::uint16_t idx[3] = {0, 1, 2};
  const int ind = b.accessor(b.view(idx, sizeof idx), TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                             TINYGLTF_TYPE_SCALAR, 3);
  tinygltf::Node& n = b.node(TINYGLTF_MODE_TRIANGLES, {{"POSITION", pos}}, ind);
  n.scale = {2, 2, 2};
  n.translation = {0, 0, 5};
  const GltfGeometry g = read_gltf_geometry(b.write("strided.gltf"));
  ASSERT_EQ(g.triangles.triangles.size(), 1u);
  ASSERT_EQ(g.triangles.xyz.size(), 9u);
  EXPECT_FLOAT_EQ(g.triangles.xyz[3], 2.f);  // corner 1 x, scaled
  EXPECT_FLOAT_EQ(g.triangles.xyz[8], 5.f);  // corner 2 z, translated
}

TEST(GltfImport, NonIndexedNormalisedAndLineStrip) {
  ModelBuilder b;
  const std::uint8_t corners[9] = {0, 0, 0, 255, 0, 0, 0, 255, 0};
  const int pos = b.accessor(b.view(corners, sizeof corners), TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                             TINYGLTF_TYPE_VEC3, 3);
  b.m.accessors[static_cast<std::size_t>(pos)].normalized = true;
  b.node(TINYGLTF_MODE_TRIANGLES, {{"POSITION", pos}});
  const float line[9] = {0, 0, 0, 0, -0.1f, 0, 0, -0.2f, 0};
  const int lp =
      b.accessor(b.view(line, sizeof line), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 3);
  b.node(TINYGLTF_MODE_LINE_STRIP, {{"POSITION", lp}});
  const GltfGeometry g = read_gltf_geometry(b.write("strip.glb"));
  ASSERT_EQ(g.triangles.triangles.size(), 1u);
  EXPECT_FLOAT_EQ(g.triangles.xyz[3], 1.f);
  ASSERT_EQ(g.strands.strand_count(), 1u);
  EXPECT_EQ(g.strands.strand_size(0), 3u);
  EXPECT_FLOAT_EQ(g.strands.positions(2, 1), -0.2f);
}

TEST(GltfImport, SparseAccessorSubstitutes) {
  ModelBuilder b;
  const float corners[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const int pos = b.accessor(b.view(corners, sizeof corners), TINYGLTF_COMPONENT_TYPE_FLOAT,
                             TINYGLTF_TYPE_VEC3, 3);
  const std::uint8_t at[1] = {2};
  const float moved[3] = {0, 3, 0};
  tinygltf::Accessor& a = b.m.accessors[static_cast<std::size_t>(pos)];
  a.sparse.isSparse = true;
  a.sparse.count = 1;
  a.sparse.indices.bufferView = b.view(at, 1);
  a.sparse.indices.byteOffset = 0;
  a.sparse.values.byteOffset = 0;
  a.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  a.sparse.values.bufferView = b.view(moved, sizeof moved);
  b.node(TINYGLTF_MODE_TRIANGLES, {{"POSITION", pos}});
  const GltfGeometry g = read_gltf_geometry(b.write("sparse.gltf"));
  ASSERT_EQ(g.triangles.xyz.size(), 9u);
  EXPECT_FLOAT_EQ(g.triangles.xyz[7], 3.f);
}

TEST(GltfImport, AccessorPastItsBufferIsAnError) {
  ModelBuilder b;
  const float corners[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const int pos = b.accessor(b.view(corners, sizeof corners), TINYGLTF_COMPONENT_TYPE_FLOAT,
                             TINYGLTF_TYPE_VEC3, 30);
  b.node(TINYGLTF_MODE_TRIANGLES, {{"POSITION", pos}});
  const std::string e = error_of(b.write("overrun.gltf"));
  EXPECT_NE(e.find("overrun.gltf"), std::string::npos) << e;
  EXPECT_NE(e.find("reaches past the end"), std::string::npos) << e;
}

TEST(GltfImport, BadGlbChunkLengthsNameTheProblem) {
  const fs::path dir = test::output_dir("gltf_import");
  write_gltf(dir / "good.glb", test::tetra_and_hair_scene());
  std::vector<std::uint8_t> bytes = read_file_bytes(dir / "good.glb");
  std::vector<std::uint8_t> bad = bytes;
  const std::uint32_t huge = 0x7FFFFFF0;
  std::memcpy(bad.data() + 12, &huge, 4);
  write_file_atomic(dir / "chunk.glb", std::span<const std::uint8_t>(bad));
  std::string e = error_of(dir / "chunk.glb");
  EXPECT_NE(e.find("chunk.glb@12"), std::string::npos) << e;
  EXPECT_NE(e.find("GLB chunk 0 length"), std::string::npos) << e;
  bytes.resize(bytes.size() - 8);
  write_file_atomic(dir / "short.glb", std::span<const std::uint8_t>(bytes));
  e = error_of(dir / "short.glb");
  EXPECT_NE(e.find("short.glb@8"), std::string::npos) << e;
  EXPECT_NE(e.find("differs from the file size"), std::string::npos) << e;
}

TEST(GltfImport, MissingPrimitivesAreNamed) {
  const fs::path dir = test::output_dir("gltf_import");
  Scene hair_only = test::tetra_and_hair_scene();
  hair_only.remove(hair_only.first_of_kind(NodeKind::Mesh)->id);
  write_gltf(dir / "hair.glb", hair_only);
  try {
    read_mesh_file(dir / "hair.glb");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("no TRIANGLES primitive"), std::string::npos);
  }
  write_file_atomic(dir / "junk.gltf", std::string("{ not json"));
  EXPECT_NE(error_of(dir / "junk.gltf").find("not a readable glTF file"), std::string::npos);
}

}  // namespace
}  // namespace ss
