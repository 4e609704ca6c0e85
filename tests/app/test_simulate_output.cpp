// What `strand-studio simulate` writes: frames written on the writer thread are the bytes the
// frame callback used to write itself, one .glb holds every frame (read back with tinygltf), a
// frame that cannot be written fails the command naming the file, and --out / --format /
// --preset misuse and a GLB beyond 4 GiB are refused before anything is written.
#include "app/cli/simulate_command.hpp"

#include "core/anim/motion_presets.hpp"
#include "core/dynamics/simulate_job.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/strand_file.hpp"
#include "support/captured_run.hpp"
#include "support/gltf_read.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>
#include <tiny_gltf.h>
#include <nlohmann/json.hpp>

#include <cstring>
#include <fstream>

namespace ss::cli {
namespace {

namespace fs = std::filesystem;

using test::Outcome;

constexpr std::size_t kFrames = 3;

Outcome simulate(const std::vector<std::string>& args) {
  return test::run_captured(run_simulate, args);
}

std::vector<std::string> demo_args(const fs::path& out) {
  return {"--demo", "straight", "--track", "shake", "--frames",
          "3",      "--guides", "50",      "--out", out.string()};
}

// The frames as the simulate command bakes them, written from the frame callback.
void bake_synchronously(const fs::path& dir) {
  fs::create_directories(dir);
  const NamedSource src = demo_animation_source("straight", 1);
  anim::MotionPresetParams p = anim::motion_preset_params(anim::MotionPreset::Shake);
  p.frames = kFrames;
  dynamics::SimulateJobOptions o;
  o.animation.guide_count = 50;
  o.frames = kFrames;
  dynamics::run_simulate_job(src.source, anim::make_motion_track(p), o, nullptr,
                             [&](std::size_t f, const dynamics::HairAnimation& a) {
                               write_strands(dir / ("frame_000" + std::to_string(f) + ".hair"),
                                             a.strands());
                             });
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(SimulateOutput, TheWriterThreadWritesTheBytesOfTheFrameCallbackAndOneGlbHoldsThemAll) {
  const fs::path dir = test::fresh_output_dir("simulate_output", "same_bytes");
  bake_synchronously(dir / "sync");
  std::vector<std::string> args = demo_args(dir / "async");
  args.insert(args.end(), {"--report", (dir / "async.json").string()});
  Outcome r = simulate(args);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("on the writer thread"), std::string::npos) << r.out;
  const nlohmann::json report = read_json(dir / "async.json");
  EXPECT_GT(report["write_ms_per_frame"].get<double>(), 0.0);
  EXPECT_GE(report["writer_wait_ms_per_frame"].get<double>(), 0.0);
  for (std::size_t f = 0; f < kFrames; ++f) {
    const std::string name = "frame_000" + std::to_string(f) + ".hair";
    EXPECT_EQ(read_file_bytes(dir / "async" / name), read_file_bytes(dir / "sync" / name)) << name;
  }

  args = demo_args(dir / "anim.glb");
  args.insert(args.end(), {"--preset", "blender"});
  r = simulate(args);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("anim.glb"), std::string::npos) << r.out;
  const tinygltf::Model m = test::load_glb(dir / "anim.glb");
  // Head, Head motion, Hair frames and a node per frame.
  ASSERT_EQ(m.nodes.size(), 3 + kFrames);
  EXPECT_EQ(m.nodes[0].name, "Head");
  EXPECT_EQ(m.nodes[1].name, "Head motion");
  EXPECT_EQ(m.nodes[2].name, "Hair frames");
  EXPECT_EQ(m.asset.extras.Get("preset").Get<std::string>(), "blender");
  ASSERT_EQ(m.animations.size(), 1u);
  ASSERT_EQ(m.animations[0].channels.size(), 2 + kFrames);
  for (std::size_t f = 0; f < kFrames; ++f) {
    const StrandSetData frame =
        read_strands(dir / "sync" / ("frame_000" + std::to_string(f) + ".hair"), {});
    const tinygltf::Node& node = m.nodes[3 + f];
    const int pos = m.meshes[node.mesh].primitives[0].attributes.at("POSITION");
    const tinygltf::Accessor& a = m.accessors[pos];
    ASSERT_EQ(a.count, frame.point_count());
    const tinygltf::BufferView& v = m.bufferViews[a.bufferView];
    ASSERT_EQ(v.byteLength, frame.positions.size() * sizeof(float));
    EXPECT_EQ(
        std::memcmp(m.buffers[0].data.data() + v.byteOffset, frame.positions.data(), v.byteLength),
        0)
        << "frame " << f;
  }
}

TEST(SimulateOutput, OneUsdLayerHoldsEveryFrameAsTimeSamples) {
  const fs::path dir = test::fresh_output_dir("simulate_output", "usd");
  std::vector<std::string> args = demo_args(dir / "anim.usda");
  args.insert(args.end(), {"--preset", "unreal"});
  const Outcome r = simulate(args);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  std::ifstream in(dir / "anim.usda");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("endTimeCode = 2\n"), std::string::npos);
  EXPECT_NE(text.find("metersPerUnit = 0.01"), std::string::npos);
  const std::size_t samples = text.find("points.timeSamples = {");
  ASSERT_NE(samples, std::string::npos);
  for (std::size_t f = 0; f < kFrames; ++f)
    EXPECT_NE(text.find("\n            " + std::to_string(f) + ": [", samples), std::string::npos)
        << "frame " << f;
}

TEST(SimulateOutput, AFrameThatCannotBeWrittenFailsNamingTheFile) {
  const fs::path dir = test::fresh_output_dir("simulate_output", "unwritable");
  // A folder where frame 1 should go: renaming the written frame over it fails, even for root.
  fs::create_directories(dir / "frames" / "frame_0001.hair");
  const Outcome r = simulate(demo_args(dir / "frames"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.err.find("frame_0001.hair"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_0000.hair"));
  EXPECT_FALSE(fs::exists(dir / "frames" / "frame_0002.hair"));
}

TEST(SimulateOutput, MisusedOutputsAreRefusedBeforeWriting) {
  const fs::path dir = test::fresh_output_dir("simulate_output", "refused");
  const std::vector<std::pair<std::vector<std::string>, std::string>> usage = {
      {demo_args(dir / "anim.gltf"), "--out"},
      {demo_args(dir / "frame.hair"), "--out"},
      {[&] {
         auto a = demo_args(dir / "anim.glb");
         a.insert(a.end(), {"--format", "ply"});
         return a;
       }(),
       "--format"},
      {[&] {
         auto a = demo_args(dir / "frames");
         a.insert(a.end(), {"--preset", "blender"});
         return a;
       }(),
       "--preset"},
      {[&] {
         auto a = demo_args(dir / "anim.glb");
         a.insert(a.end(), {"--preset", "lightwave"});
         return a;
       }(),
       "blender"},
  };
  for (const auto& [args, word] : usage) {
    const Outcome r = simulate(args);
    EXPECT_EQ(r.code, 2) << args[9] << ": " << r.err;
    EXPECT_NE(r.err.find(word), std::string::npos) << r.err;
  }
  EXPECT_TRUE(fs::is_empty(dir));
  // 400 frames of 1,000,000 points are 4.8 GB: refused before the simulation starts.
  std::vector<std::string> big = demo_args(dir / "big.glb");
  big[5] = "400";
  const Outcome r = simulate(big);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("big.glb"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("4 GiB"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("ms per frame"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_empty(dir));
}

}  // namespace
}  // namespace ss::cli
