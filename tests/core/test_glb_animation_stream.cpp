// The streaming GLB animation (open_animation_file for .glb): every frame read back with
// tinygltf, laid out as write_gltf lays out the same BakedAnimation, nothing left behind without
// finish(), the 4 GiB refusal, and the checks of a frame's layout.
#include "core/io/animation_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/glb_animation_stream.hpp"
#include "core/io/gltf_export.hpp"
#include "support/gltf_read.hpp"
#include "support/test_paths.hpp"
#include "support/tetra_scene.hpp"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cstring>

namespace ss {
namespace {

namespace fs = std::filesystem;

struct Fixture {
  Scene scene = test::tetra_and_hair_scene();
  NodeId tetra = scene.order()[0];
  NodeId hair = scene.order()[1];
  std::size_t frames = 4;

  AnimationFileLayout layout() const {
    AnimationFileLayout l;
    l.frames = frames;
    l.frames_per_second = 24;
    l.rigid_nodes = {tetra};
    l.replaces = hair;
    l.strands = scene.find(hair)->as<StrandSetData>();
    return l;
  }
  anim::RigidPose pose(std::size_t f) const {
    anim::RigidPose p;
    p.rotation = Eigen::AngleAxisf(0.1f * static_cast<float>(f), Eigen::Vector3f::UnitY());
    p.translation = Eigen::Vector3f(0.01f * static_cast<float>(f), 0, 0);
    return p;
  }
  std::shared_ptr<StrandSetData> strands(std::size_t f) const {
    auto s = std::make_shared<StrandSetData>(*scene.find(hair)->as<StrandSetData>());
    s->positions.array() += 0.001f * static_cast<float>(f * f + 1);
    return s;
  }
};

// The bytes an accessor covers.
const unsigned char* accessor_bytes(const tinygltf::Model& m, int accessor) {
  const tinygltf::Accessor& a = m.accessors[accessor];
  const tinygltf::BufferView& v = m.bufferViews[a.bufferView];
  return m.buffers[v.buffer].data.data() + v.byteOffset + a.byteOffset;
}

fs::path write_stream(const Fixture& fx, const fs::path& path) {
  auto writer = open_animation_file(path, fx.scene, {}, fx.layout());
  for (std::size_t f = 0; f < fx.frames; ++f) writer->write_frame(fx.pose(f), *fx.strands(f));
  const ExportSummary summary = writer->finish();
  EXPECT_EQ(summary.animated_frames, fx.frames);
  EXPECT_EQ(summary.meshes, 1u);
  return path;
}

TEST(GlbAnimationStream, EveryFrameReadsBack) {
  const Fixture fx;
  const fs::path dir = test::fresh_output_dir("glb_animation_stream", "every_frame");
  const tinygltf::Model m = test::load_glb(write_stream(fx, dir / "anim.glb"));
  // Tetra, Head motion, Hair frames and one node per frame.
  ASSERT_EQ(m.nodes.size(), 3 + fx.frames);
  EXPECT_EQ(m.nodes[1].name, "Head motion");
  EXPECT_EQ(m.nodes[1].children, std::vector<int>{0});
  ASSERT_EQ(m.animations.size(), 1u);
  EXPECT_EQ(m.animations[0].name, "Baked");
  ASSERT_EQ(m.animations[0].channels.size(), 2 + fx.frames);
  const Eigen::Quaternionf q0 = fx.pose(0).rotation;
  EXPECT_NEAR(m.nodes[1].rotation[3], q0.w(), 1e-7);
  for (std::size_t f = 0; f < fx.frames; ++f) {
    const tinygltf::Node& node = m.nodes[3 + f];
    const tinygltf::Primitive& p = m.meshes[node.mesh].primitives[0];
    EXPECT_EQ(p.mode, TINYGLTF_MODE_LINE);
    const int pos = p.attributes.at("POSITION");
    const auto expected = fx.strands(f);
    ASSERT_EQ(m.accessors[pos].count, expected->point_count());
    EXPECT_EQ(std::memcmp(accessor_bytes(m, pos), expected->positions.data(),
                          expected->positions.size() * sizeof(float)),
              0)
        << "frame " << f;
    EXPECT_FLOAT_EQ(m.accessors[pos].minValues[1], expected->positions.col(1).minCoeff());
    EXPECT_FLOAT_EQ(m.accessors[pos].maxValues[0], expected->positions.col(0).maxCoeff());
    EXPECT_EQ(m.accessors[p.indices].count, 2 * expected->segment_count());
    EXPECT_EQ(m.animations[0].channels[2 + f].target_node, static_cast<int>(3 + f));
    EXPECT_EQ(m.animations[0].channels[2 + f].target_path, "scale");
  }
  // The head's rotation keys.
  const tinygltf::AnimationSampler& rot =
      m.animations[0].samplers[m.animations[0].channels[0].sampler];
  ASSERT_EQ(m.accessors[rot.output].count, fx.frames);
  const float* q = reinterpret_cast<const float*>(accessor_bytes(m, rot.output));
  EXPECT_FLOAT_EQ(q[4 * 3 + 1], fx.pose(3).rotation.normalized().y());
  EXPECT_FLOAT_EQ(m.accessors[rot.input].maxValues[0], 3.f / 24.f);
}

TEST(GlbAnimationStream, LaidOutAsWriteGltfLaysOutTheSameAnimation) {
  const Fixture fx;
  const fs::path dir = test::fresh_output_dir("glb_animation_stream", "as_write_gltf");
  BakedAnimation a;
  a.frames_per_second = 24;
  a.rigid_nodes = {fx.tetra};
  a.replaces = fx.hair;
  for (std::size_t f = 0; f < fx.frames; ++f) {
    a.rotations.push_back(fx.pose(f).rotation);
    a.translations.push_back(fx.pose(f).translation);
    a.strand_frames.push_back(fx.strands(f));
  }
  write_gltf(dir / "whole.glb", fx.scene, {}, &a);
  const tinygltf::Model whole = test::load_glb(dir / "whole.glb");
  const tinygltf::Model streamed = test::load_glb(write_stream(fx, dir / "streamed.glb"));
  ASSERT_EQ(streamed.nodes.size(), whole.nodes.size());
  for (std::size_t n = 0; n < whole.nodes.size(); ++n) {
    EXPECT_EQ(streamed.nodes[n].name, whole.nodes[n].name);
    EXPECT_EQ(streamed.nodes[n].children, whole.nodes[n].children);
    EXPECT_EQ(streamed.nodes[n].scale, whole.nodes[n].scale);
  }
  EXPECT_EQ(streamed.scenes[0].nodes, whole.scenes[0].nodes);
  ASSERT_EQ(streamed.animations[0].channels.size(), whole.animations[0].channels.size());
  for (std::size_t c = 0; c < whole.animations[0].channels.size(); ++c) {
    const auto& s = streamed.animations[0];
    const auto& w = whole.animations[0];
    EXPECT_EQ(s.channels[c].target_node, w.channels[c].target_node);
    EXPECT_EQ(s.channels[c].target_path, w.channels[c].target_path);
    const auto& ss = s.samplers[s.channels[c].sampler];
    const auto& ws = w.samplers[w.channels[c].sampler];
    EXPECT_EQ(ss.interpolation, ws.interpolation);
    ASSERT_EQ(streamed.accessors[ss.output].count, whole.accessors[ws.output].count);
    const std::size_t bytes = whole.bufferViews[whole.accessors[ws.output].bufferView].byteLength;
    EXPECT_EQ(
        std::memcmp(accessor_bytes(streamed, ss.output), accessor_bytes(whole, ws.output), bytes),
        0)
        << "channel " << c;
  }
}

TEST(GlbAnimationStream, DestroyedWithoutFinishLeavesNothing) {
  const Fixture fx;
  const fs::path dir = test::fresh_output_dir("glb_animation_stream", "no_finish");
  {
    auto writer = open_animation_file(dir / "anim.glb", fx.scene, {}, fx.layout());
    writer->write_frame(fx.pose(0), *fx.strands(0));
    EXPECT_FALSE(fs::exists(dir / "anim.glb"));
  }
  EXPECT_TRUE(fs::is_empty(dir));
  // finish() before the last frame refuses, and leaves nothing either.
  {
    auto writer = open_animation_file(dir / "anim.glb", fx.scene, {}, fx.layout());
    writer->write_frame(fx.pose(0), *fx.strands(0));
    EXPECT_THROW(writer->finish(), FileError);
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(GlbAnimationStream, FramesOfAnotherLayoutAreRefused) {
  const Fixture fx;
  const fs::path dir = test::fresh_output_dir("glb_animation_stream", "bad_frames");
  auto writer = open_animation_file(dir / "anim.glb", fx.scene, {}, fx.layout());
  StrandSetData other = StrandSetData::uniform(3, 2);
  EXPECT_THROW(writer->write_frame(fx.pose(0), other), std::invalid_argument);
  auto nan = fx.strands(0);
  nan->positions(1, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(writer->write_frame(fx.pose(0), *nan), std::invalid_argument);
  for (std::size_t f = 0; f < fx.frames; ++f) writer->write_frame(fx.pose(f), *fx.strands(f));
  EXPECT_THROW(writer->write_frame(fx.pose(0), *fx.strands(0)), std::invalid_argument);
}

TEST(GlbAnimationStream, SizeOfTheFile) {
  // Header 12, JSON chunk 8 + 100 (rounded up to 4), BIN chunk 8 + 10 static bytes (rounded up
  // to 12), then per frame 5 points of 12 bytes and a 28-byte pose.
  EXPECT_EQ(glb_animation_bytes(98, 10, 2, 5), 12u + 8 + 100 + 8 + 12 + 2 * (60 + 28));
  // 240 frames of the demo's 10,000 x 100 points fit; 400 do not.
  EXPECT_LT(glb_animation_bytes(300'000, 20'000'000, 240, 1'000'000), kGlbMaxBytes);
  EXPECT_GT(glb_animation_bytes(300'000, 20'000'000, 400, 1'000'000), kGlbMaxBytes);
}

TEST(GlbAnimationStream, RefusesASequenceBeyond4GiBBeforeWriting) {
  const Fixture fx;
  const fs::path dir = test::fresh_output_dir("glb_animation_stream", "too_big");
  AnimationFileLayout layout = fx.layout();
  layout.strands = std::make_shared<const StrandSetData>(StrandSetData::uniform(10'000, 100));
  layout.replaces = 0;
  layout.frames = 400;
  try {
    open_animation_file(dir / "big.glb", fx.scene, {}, layout);
    FAIL() << "no refusal";
  } catch (const FileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("big.glb"), std::string::npos) << what;
    EXPECT_NE(what.find("4 GiB"), std::string::npos) << what;
    EXPECT_NE(what.find(".usda"), std::string::npos) << what;
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(AnimationFile, DispatchesByExtension) {
  EXPECT_TRUE(is_animation_file("a.glb"));
  EXPECT_TRUE(is_animation_file("a.GLB"));
  EXPECT_TRUE(is_animation_file("a.usda"));
  EXPECT_FALSE(is_animation_file("a.gltf"));
  EXPECT_FALSE(is_animation_file("frames"));
  const Fixture fx;
  const fs::path dir = test::fresh_output_dir("glb_animation_stream", "dispatch");
  EXPECT_THROW(open_animation_file(dir / "a.gltf", fx.scene, {}, fx.layout()), FileError);
  EXPECT_THROW(open_animation_file(dir / "missing" / "a.glb", fx.scene, {}, fx.layout()),
               FileError);
  EXPECT_TRUE(fs::is_empty(dir));
}

}  // namespace
}  // namespace ss
