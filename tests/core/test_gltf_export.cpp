#include "core/io/file_error.hpp"
#include "core/io/gltf_export.hpp"
#include "support/test_paths.hpp"
#include "support/tetra_scene.hpp"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

namespace fs = std::filesystem;

namespace ss {
namespace {

Scene make_scene() {
  Scene scene = test::tetra_and_hair_scene();
  auto hidden =
      std::make_shared<StrandSetData>(StrandSetData::from_polylines({{{0, 0, 0}, {1, 1, 1}}}));
  const NodeId h = scene.add("Hidden", std::shared_ptr<const StrandSetData>(hidden));
  scene.set_visible(h, false);
  auto rig = std::make_shared<CameraRigData>();
  Camera c;
  c.name = "front";
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 500;
  c.cx = 320;
  c.cy = 240;
  // Camera at (0, 0, 2) looking down -z at the origin, image y down = world -y: world-to-camera
  // rotation of 180° about x.
  c.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  c.translation = -(c.rotation * Eigen::Vector3d(0, 0, 2));
  rig->cameras.push_back(c);
  scene.add("Cameras", std::shared_ptr<const CameraRigData>(rig));
  return scene;
}

// Structural rules of the glTF 2.0 specification the Khronos validator checks for these files.
void expect_valid(const tinygltf::Model& m) {
  ASSERT_EQ(m.buffers.size(), 1u);
  for (const auto& view : m.bufferViews) {
    EXPECT_EQ(view.buffer, 0);
    EXPECT_LE(view.byteOffset + view.byteLength, m.buffers[0].data.size());
    EXPECT_EQ(view.byteOffset % 4, 0u);
  }
  for (const auto& a : m.accessors) {
    ASSERT_GE(a.bufferView, 0);
    const auto& view = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
    const std::size_t size = tinygltf::GetComponentSizeInBytes(a.componentType) *
                             tinygltf::GetNumComponentsInType(a.type);
    EXPECT_LE(a.byteOffset + a.count * size, view.byteLength);
    EXPECT_GT(a.count, 0u);
  }
  for (const auto& mesh : m.meshes)
    for (const auto& p : mesh.primitives) {
      const auto& pos = m.accessors[static_cast<std::size_t>(p.attributes.at("POSITION"))];
      EXPECT_EQ(pos.minValues.size(), 3u);  // required for POSITION
      EXPECT_EQ(pos.maxValues.size(), 3u);
      const auto& idx = m.accessors[static_cast<std::size_t>(p.indices)];
      EXPECT_EQ(m.bufferViews[static_cast<std::size_t>(idx.bufferView)].target,
                TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
      const auto* index = reinterpret_cast<const std::uint32_t*>(
          m.buffers[0].data.data() +
          m.bufferViews[static_cast<std::size_t>(idx.bufferView)].byteOffset);
      for (std::size_t i = 0; i < idx.count; ++i) EXPECT_LT(index[i], pos.count);
      EXPECT_EQ(idx.count % (p.mode == TINYGLTF_MODE_LINE ? 2 : 3), 0u);
      for (const auto& [name, accessor] : p.attributes)
        EXPECT_EQ(m.accessors[static_cast<std::size_t>(accessor)].count, pos.count) << name;
    }
}

tinygltf::Model load(const fs::path& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = path.extension() == ".glb"
                      ? loader.LoadBinaryFromFile(&model, &err, &warn, path.string())
                      : loader.LoadASCIIFromFile(&model, &err, &warn, path.string());
  EXPECT_TRUE(ok) << err;
  EXPECT_TRUE(warn.empty()) << warn;
  return model;
}

TEST(GltfExport, MeshesStrandsAndCamerasRoundTrip) {
  const Scene scene = make_scene();
  for (const char* name : {"scene.glb", "scene.gltf"}) {
    const fs::path path = test::output_dir("gltf_export") / name;
    fs::remove(path);
    const GltfExportSummary summary = write_gltf(path, scene);
    EXPECT_EQ(summary.meshes, 1u);
    EXPECT_EQ(summary.strand_sets, 1u);  // the hidden set is left out
    EXPECT_EQ(summary.cameras, 1u);
    EXPECT_EQ(summary.triangles, 4u);
    EXPECT_EQ(summary.segments, 3u);
    const tinygltf::Model m = load(path);
    expect_valid(m);
    ASSERT_EQ(m.nodes.size(), 3u);
    ASSERT_EQ(m.meshes.size(), 2u);
    const auto& hair = m.meshes[1].primitives[0];
    EXPECT_EQ(hair.mode, TINYGLTF_MODE_LINE);
    EXPECT_TRUE(hair.attributes.count("COLOR_0"));
    EXPECT_EQ(m.accessors[static_cast<std::size_t>(hair.indices)].count, 6u);
    EXPECT_EQ(m.accessors[static_cast<std::size_t>(hair.attributes.at("POSITION"))].minValues[1],
              -0.2f);
    EXPECT_EQ(m.nodes[1].name, "Hair");
    ASSERT_EQ(m.nodes[1].matrix.size(), 16u);
    EXPECT_DOUBLE_EQ(m.nodes[1].matrix[13], 1.0);  // translation y, column-major
    ASSERT_EQ(m.cameras.size(), 1u);
    EXPECT_NEAR(m.cameras[0].perspective.yfov, 2 * std::atan(240.0 / 500.0), 1e-12);
    EXPECT_DOUBLE_EQ(m.cameras[0].perspective.aspectRatio, 640.0 / 480.0);
    // The glTF camera looks down its -z: in the world that must be towards the origin.
    const auto& cm = m.nodes[2].matrix;
    ASSERT_EQ(cm.size(), 16u);
    const Eigen::Vector3d forward(-cm[8], -cm[9], -cm[10]), up(cm[4], cm[5], cm[6]),
        centre(cm[12], cm[13], cm[14]);
    EXPECT_LT((centre - Eigen::Vector3d(0, 0, 2)).norm(), 1e-12);
    EXPECT_LT((forward - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
    EXPECT_LT((up - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
  }
}

TEST(GltfExport, GlbHeaderAndErrors) {
  const fs::path path = test::output_dir("gltf_export") / "header.glb";
  write_gltf(path, make_scene());
  std::ifstream in(path, std::ios::binary);
  std::uint32_t header[3];
  in.read(reinterpret_cast<char*>(header), sizeof header);
  EXPECT_EQ(header[0], 0x46546C67u);  // "glTF"
  EXPECT_EQ(header[1], 2u);
  EXPECT_EQ(header[2], fs::file_size(path));
  EXPECT_THROW(write_gltf(test::output_dir("gltf_export") / "x.obj", make_scene()), FileError);
  EXPECT_THROW(write_gltf(test::output_dir("gltf_export") / "empty.glb", Scene{}), FileError);
}

std::vector<float> read_floats(const tinygltf::Model& m, int accessor) {
  const auto& a = m.accessors[static_cast<std::size_t>(accessor)];
  const auto& view = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
  const std::size_t n =
      a.count * static_cast<std::size_t>(tinygltf::GetNumComponentsInType(a.type));
  std::vector<float> out(n);
  std::memcpy(out.data(), m.buffers[0].data.data() + view.byteOffset + a.byteOffset,
              n * sizeof(float));
  return out;
}

int node_named(const tinygltf::Model& m, const std::string& name) {
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    if (m.nodes[i].name == name) return static_cast<int>(i);
  return -1;
}

TEST(GltfExport, BakedAnimationMovesTheHeadAndFlipsThroughStrandFrames) {
  const Scene scene = make_scene();
  GltfAnimation a;
  a.frames_per_second = 30;
  NodeId hair = 0;
  for (NodeId id : scene.order()) {
    if (scene.find(id)->name == "Tetra") a.rigid_nodes.push_back(id);
    if (scene.find(id)->name == "Hair") hair = id;
  }
  a.replaces = hair;
  const auto rest = scene.find(hair)->as<StrandSetData>();
  for (int f = 0; f < 3; ++f) {
    a.rotations.push_back(
        Eigen::Quaternionf(Eigen::AngleAxisf(0.2f * f, Eigen::Vector3f::UnitY())));
    a.translations.push_back(Eigen::Vector3f(0, 0.01f * f, 0));
    auto frame = std::make_shared<StrandSetData>(*rest);
    frame->positions.array() += 0.05f * f;
    a.strand_frames.push_back(frame);
  }
  const fs::path path = test::output_dir("gltf_export") / "animated.glb";
  const GltfExportSummary summary = write_gltf(path, scene, {}, &a);
  EXPECT_EQ(summary.animated_frames, 3u);
  const tinygltf::Model m = load(path);
  expect_valid(m);
  ASSERT_EQ(m.animations.size(), 1u);
  const tinygltf::Animation& anim = m.animations[0];
  EXPECT_EQ(anim.channels.size(), 2u + 3u);  // head rotation, translation; one scale per frame

  // The mesh hangs under the animated head node with its rest placement; the rest hair is
  // replaced by the frames.
  const int head = node_named(m, "Head motion"), tetra = node_named(m, "Tetra");
  ASSERT_GE(head, 0);
  ASSERT_GE(tetra, 0);
  EXPECT_EQ(m.nodes[static_cast<std::size_t>(head)].children, std::vector<int>{tetra});
  const auto& roots = m.scenes[0].nodes;
  EXPECT_EQ(std::count(roots.begin(), roots.end(), tetra), 0);
  EXPECT_EQ(node_named(m, "Hair"), -1);
  for (const auto& c : anim.channels) {
    const auto& sampler = anim.samplers[static_cast<std::size_t>(c.sampler)];
    const std::vector<float> t = read_floats(m, sampler.input);
    const std::vector<float> v = read_floats(m, sampler.output);
    for (std::size_t i = 1; i < t.size(); ++i) EXPECT_GT(t[i], t[i - 1]);
    const auto& input = m.accessors[static_cast<std::size_t>(sampler.input)];
    ASSERT_EQ(input.minValues.size(), 1u);  // required for sampler inputs
    EXPECT_FLOAT_EQ(static_cast<float>(input.minValues[0]), t.front());
    EXPECT_FLOAT_EQ(static_cast<float>(input.maxValues[0]), t.back());
    if (c.target_node == head && c.target_path == "rotation") {
      ASSERT_EQ(v.size(), 12u);
      const Eigen::Quaternionf q1(v[7], v[4], v[5], v[6]);  // x y z w in glTF
      EXPECT_LT(q1.angularDistance(a.rotations[1]), 1e-6f);
      EXPECT_EQ(sampler.interpolation, "LINEAR");
    } else if (c.target_node == head) {
      EXPECT_EQ(c.target_path, "translation");
      ASSERT_EQ(v.size(), 9u);
      EXPECT_FLOAT_EQ(v[7], 0.02f);
    } else {
      // Flipbook: the node of frame f is scaled 1 from f / fps to (f + 1) / fps, else 0.
      EXPECT_EQ(c.target_path, "scale");
      EXPECT_EQ(sampler.interpolation, "STEP");
      const std::string& name = m.nodes[static_cast<std::size_t>(c.target_node)].name;
      const int f = std::stoi(name.substr(name.size() - 4));
      for (std::size_t k = 0; k < t.size(); ++k) {
        const int key_frame = static_cast<int>(std::lround(t[k] * 30));
        EXPECT_FLOAT_EQ(v[3 * k], key_frame == f ? 1.f : 0.f) << name << " key " << k;
      }
      const auto& mesh =
          m.meshes[static_cast<std::size_t>(m.nodes[static_cast<std::size_t>(c.target_node)].mesh)];
      const std::vector<float> xyz = read_floats(m, mesh.primitives[0].attributes.at("POSITION"));
      EXPECT_NEAR(xyz[0], rest->positions(0, 0) + 0.05f * f, 1e-6f);
    }
  }

  GltfAnimation bad = a;
  bad.translations.pop_back();
  EXPECT_THROW(write_gltf(path, scene, {}, &bad), std::invalid_argument);
  bad = a;
  bad.rotations[1].w() = std::nanf("");
  EXPECT_THROW(write_gltf(path, scene, {}, &bad), std::invalid_argument);
}

}  // namespace
}  // namespace ss
