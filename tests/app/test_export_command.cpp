// `strand-studio export` (and the glTF / USD outputs of convert and groom) through their entry
// points: the scene written, the preset recorded, and exit codes and messages for bad usage.
#include "app/cli/convert_command.hpp"
#include "app/cli/export_command.hpp"
#include "app/cli/groom_command.hpp"
#include "core/io/strand_file.hpp"
#include "support/captured_run.hpp"
#include "support/gltf_read.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <filesystem>
#include <fstream>
#include <set>

namespace fs = std::filesystem;

namespace ss::cli {
namespace {

test::Outcome run_export(const std::vector<std::string>& words) {
  return test::run_captured(
      [](const std::vector<std::string>& w) { return run_subcommand(export_subcommand(), w); },
      words);
}

std::set<std::string> node_names(const fs::path& glb) {
  const tinygltf::Model model = test::load_glb(glb);
  std::set<std::string> names;
  for (const auto& n : model.nodes) names.insert(n.name);
  return names;
}

TEST(ExportCommand, DemoSceneForBlender) {
  const fs::path out = test::output_dir("export_command") / "demo.glb";
  fs::remove(out);
  const auto r = run_export({"--demo", "straight", "--out", out.string(), "--preset", "blender"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("for Blender: metres, z up"), std::string::npos) << r.out;
  const auto names = node_names(out);
  EXPECT_TRUE(names.count("Head")) << r.out;
  EXPECT_TRUE(names.count("Hair"));
  EXPECT_TRUE(names.count("Guides"));
}

TEST(ExportCommand, NodesPicksWhatIsWritten) {
  const fs::path out = test::output_dir("export_command") / "guides.glb";
  const auto r = run_export({"--demo", "straight", "--out", out.string(), "--nodes", "Guides"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(node_names(out), std::set<std::string>{"Guides"});
}

TEST(ExportCommand, UsdLayerForUnreal) {
  const fs::path out = test::output_dir("export_command") / "guides.usda";
  const auto r = run_export({"--demo", "straight", "--out", out.string(), "--nodes", "Head,Guides",
                             "--preset", "unreal"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(text.rfind("#usda 1.0\n", 0), 0u);
  EXPECT_NE(text.find("metersPerUnit = 0.01"), std::string::npos);
  EXPECT_NE(text.find("upAxis = \"Z\""), std::string::npos);
  EXPECT_NE(text.find("def BasisCurves \"Guides\""), std::string::npos);
  EXPECT_NE(text.find("def GeomSubset \"scalp\""), std::string::npos);
}

TEST(ExportCommand, TrackBakesTheHairAndWritesItAnimated) {
  const fs::path out = test::output_dir("export_command") / "nod.glb";
  const auto r = run_export({"--demo", "straight", "--track", "nod", "--frames", "2", "--out",
                             out.string(), "--preset", "maya"});
  ASSERT_EQ(r.code, 0) << r.err;
  const tinygltf::Model model = test::load_glb(out);
  ASSERT_EQ(model.animations.size(), 1u);
  EXPECT_EQ(model.asset.extras.Get("preset").Get<std::string>(), "maya");
  const auto names = node_names(out);
  EXPECT_TRUE(names.count("Head motion"));
  EXPECT_EQ(run_export({"--demo", "straight", "--track", "nod", "--out", out.string()}).code, 2);
  EXPECT_EQ(run_export({"--demo", "straight", "--track", "nod", "--frames", "2", "--nodes", "Hair",
                        "--out", out.string()})
                .code,
            2);
}

TEST(ExportCommand, BadUsageAndBadNamesSayWhat) {
  const fs::path dir = test::output_dir("export_command");
  auto r = run_export({"--demo", "straight", "--out", (dir / "x.fbx").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(".gltf, .glb or .usda"), std::string::npos) << r.err;
  r = run_export({"--demo", "straight", "--out", (dir / "x.glb").string(), "--preset", "max"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("studio, blender, unreal, maya or houdini"), std::string::npos) << r.err;
  r = run_export({"--out", (dir / "x.glb").string()});
  EXPECT_EQ(r.code, 2) << r.err;
  const fs::path absent = dir / "absent.glb";
  fs::remove(absent);
  r = run_export({"--demo", "straight", "--out", absent.string(), "--nodes", "Wig"});
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(test::line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("'Wig'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(absent));
}

TEST(ExportCommand, ConvertWritesGltfOfOneStrandSet) {
  const fs::path dir = test::output_dir("export_command");
  const fs::path in = dir / "two.obj", out = dir / "two.glb";
  write_strands(in, StrandSetData::from_polylines({{{0, 1, 0}, {0, 0.9f, 0}, {0, 0.8f, 0.1f}},
                                                   {{0.1f, 1, 0}, {0.1f, 0.9f, 0}}}));
  const auto r = test::run_captured(run_convert, {in.string(), out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(node_names(out), std::set<std::string>{"two"});
  const StrandSetData back = read_strands(out, {});
  EXPECT_EQ(back.strand_count(), 2u);
  EXPECT_EQ(back.point_count(), 5u);
}

TEST(ExportCommand, GroomWritesHeadGuidesAndFibres) {
  const fs::path out = test::output_dir("export_command") / "groom.glb";
  const auto r = test::run_captured(
      run_groom, {"--demo", "straight", "--count", "200", "--points", "8", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(node_names(out), (std::set<std::string>{"Head", "Guides", "Hair"}));
}

}  // namespace
}  // namespace ss::cli
