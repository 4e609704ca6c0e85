// Tests of `strand-studio groom` through run_groom: the demo, a project and a mesh file with
// guides as sources, the written strands, and exit codes and messages for bad usage and input.
#include "app/cli/groom_command.hpp"

#include "core/geom/hair_volume.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/project_file.hpp"
#include "core/io/strand_file.hpp"
#include "core/synthetic/demo_scene.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include "support/captured_run.hpp"

#include <string>
#include <vector>

namespace ss::cli {
namespace {

namespace fs = std::filesystem;

using test::Outcome;

Outcome groom(const std::vector<std::string>& args) {
  return test::run_captured(run_groom, args);
}

TEST(GroomCommand, GrowsOnTheDemo) {
  const fs::path out = test::output_dir("groom_command") / "demo.hair";
  fs::remove(out);
  const Outcome r = groom({"--demo", "wavy", "--count", "3000", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("48 guides"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("roots: 3000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("hair volume from the demo's hairstyle"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wrote"), std::string::npos);
  const StrandSetData fibres = read_strands(out, {});
  EXPECT_EQ(fibres.strand_count(), 3000u);
  EXPECT_EQ(fibres.point_count(), 300000u);
  // The printed fraction is the real one: at least 99 % inside the demo's hair volume.
  Scene scene;
  const auto nodes = synthetic::build_demo_scene(scene, synthetic::HairPreset::Wavy);
  const auto volume = geom::build_hair_volume(*scene.find(nodes.head)->as<MeshData>(),
                                              *scene.find(nodes.hair)->as<StrandSetData>());
  EXPECT_GE(geom::hair_volume_inside_fraction(volume, fibres), 0.99);
}

TEST(GroomCommand, GrowsFromAProjectAndFromAMeshFile) {
  const fs::path dir = test::output_dir("groom_command");
  Scene scene;
  const auto nodes = synthetic::build_demo_scene(scene, synthetic::HairPreset::Straight);
  save_project(scene, dir / "demo.ssproj");
  Outcome r = groom({"--project", (dir / "demo.ssproj").string(), "--count", "500", "--points",
                     "30", "--weights", "barycentric", "--clump", "0.2", "--frizz", "0.002",
                     "--length-variation", "0.1", "--out", (dir / "project.ply").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("strand set 'Hair'"), std::string::npos) << r.out;
  StrandSetData fibres = read_strands(dir / "project.ply", {});
  EXPECT_EQ(fibres.strand_count(), 500u);
  EXPECT_EQ(fibres.point_count(), 500u * 30u);

  write_mesh_file(dir / "head.ply", *scene.find(nodes.head)->as<MeshData>());
  GuideSetData guides = *scene.find(nodes.guides)->as<GuideSetData>();
  write_strands(dir / "guides.data", guides.curves);
  r = groom({"--mesh", (dir / "head.ply").string(), "--scalp-label", "scalp", "--guides",
             (dir / "guides.data").string(), "--count", "400", "--out",
             (dir / "mesh.obj").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("the fibres themselves"), std::string::npos) << r.out;
  fibres = read_strands(dir / "mesh.obj", {});
  EXPECT_EQ(fibres.strand_count(), 400u);
  // The same label by number.
  r = groom({"--mesh", (dir / "head.ply").string(), "--scalp-label", "1", "--guides",
             (dir / "guides.data").string(), "--count", "100", "--no-contain", "--out",
             (dir / "mesh.data").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("hair volume"), std::string::npos) << r.out;
}

TEST(GroomCommand, UsageErrorsExitTwo) {
  const std::string out = (test::output_dir("groom_command") / "x.hair").string();
  const std::vector<std::vector<std::string>> bad = {
      {"--count", "10", "--out", out},
      {"--demo", "wavy", "--project", "p.ssproj", "--out", out},
      {"--demo", "wavy"},
      {"--demo", "wavy", "--out", "x.txt"},
      {"--demo", "wavy", "--out", out, "--count", "0"},
      {"--demo", "wavy", "--out", out, "--count", "many"},
      {"--demo", "wavy", "--out", out, "--points", "1"},
      {"--demo", "wavy", "--out", out, "--weights", "nearest"},
      {"--demo", "wavy", "--out", out, "--clump", "3"},
      {"--demo", "bald", "--out", out},
      {"--mesh", "m.ply", "--out", out},
      {"--demo", "wavy", "--guides", "g.hair", "--out", out},
      {"--mesh", "m.ply", "--scalp-label", "-1", "--guides", "g.hair", "--out", out},
      {"--demo", "wavy", "--out", out, "--bogus"},
      {"stray"}};
  for (const auto& args : bad) {
    const Outcome r = groom(args);
    EXPECT_EQ(r.code, 2) << args[0] << " " << (args.size() > 1 ? args[1] : "") << ": " << r.err;
    EXPECT_NE(r.err.find("strand-studio groom:"), std::string::npos);
  }
  const Outcome help = groom({"--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--scalp-label"), std::string::npos);
}

TEST(GroomCommand, BadFilesExitOneNamingTheFile) {
  const fs::path dir = test::output_dir("groom_command");
  const std::string out = (dir / "never.hair").string();
  fs::remove(out);
  Outcome r = groom({"--project", (dir / "missing.ssproj").string(), "--out", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("missing.ssproj"), std::string::npos) << r.err;
  r = groom({"--mesh", (dir / "missing.ply").string(), "--scalp-label", "scalp", "--guides",
             (dir / "missing.hair").string(), "--out", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("missing.ply"), std::string::npos) << r.err;
  // A mesh without labels, and one whose label has no faces.
  MeshData unlabelled = synthetic::make_head_bust();
  unlabelled.labels.clear();
  write_mesh_file(dir / "plain.obj", unlabelled);
  write_strands(
      dir / "one.hair",
      StrandSetData::from_polylines({{Eigen::Vector3f(0, 0.1f, 0), Eigen::Vector3f(0, 0.2f, 0)}}));
  r = groom({"--mesh", (dir / "plain.obj").string(), "--scalp-label", "scalp", "--guides",
             (dir / "one.hair").string(), "--out", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no per-vertex labels"), std::string::npos) << r.err;
  write_mesh_file(dir / "head.ply", synthetic::make_head_bust());
  r = groom({"--mesh", (dir / "head.ply").string(), "--scalp-label", "hair", "--guides",
             (dir / "one.hair").string(), "--out", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("labelled hair"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace ss::cli
