// Tests of `strand-studio simulate` through run_simulate: the demo under a preset with a
// report, a project with a CSV track and no mesh, the project's own pose track, and exit codes
// and messages for bad usage and bad input; train-dynamics writing a model that simulate
// --driver learned bakes with, the rigid driver, and a bad model file.
#include "app/cli/simulate_command.hpp"
#include "app/cli/train_dynamics_command.hpp"

#include "core/anim/motion_presets.hpp"
#include "core/anim/pose_track_io.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/project_file.hpp"
#include "core/io/strand_file.hpp"
#include "core/synthetic/hairstyle.hpp"
#include "core/synthetic/head_mesh.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include "support/captured_run.hpp"

#include <fstream>
#include <string>
#include <vector>

namespace ss::cli {
namespace {

namespace fs = std::filesystem;

using test::Outcome;

Outcome simulate(const std::vector<std::string>& args) {
  return test::run_captured(run_simulate, args);
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(SimulateCommand, BakesTheDemoWithAReport) {
  const fs::path dir = test::output_dir("simulate_command") / "demo";
  fs::remove_all(dir);
  const fs::path report = dir.parent_path() / "demo_report.json";
  const Outcome r =
      simulate({"--demo", "straight", "--track", "shake", "--frames", "4", "--out", dir.string(),
                "--report", report.string(), "--guides", "200", "--format", "data"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("demo straight: 10000 strands"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the analytic demo bust"), std::string::npos) << r.out;
  for (int f = 0; f < 4; ++f) {
    const fs::path file = dir / ("frame_000" + std::to_string(f) + ".data");
    ASSERT_TRUE(fs::exists(file)) << file;
  }
  EXPECT_FALSE(fs::exists(dir / "frame_0004.data"));
  const StrandSetData last = read_strands(dir / "frame_0003.data", {});
  EXPECT_EQ(last.strand_count(), 10000u);
  const nlohmann::json j = read_json(report);
  EXPECT_EQ(j["frames"], 4);
  EXPECT_EQ(j["guides"], 200);
  EXPECT_GT(j["ms_per_frame"].get<double>(), 0.0);
  for (const char* stage : {"root_transform", "guide_sim", "collisions", "follow"})
    EXPECT_TRUE(j["ms_per_frame_by_stage"].contains(stage)) << stage;
  EXPECT_LT(j["max_segment_length_error"].get<double>(), 1e-3);
  EXPECT_LE(j["max_penetration_m"].get<double>(), 1e-3);
  EXPECT_EQ(j["max_root_error_m"].get<double>(), 0.0);
}

TEST(SimulateCommand, ProjectWithATrackFileAndItsOwnTrack) {
  const fs::path dir = test::output_dir("simulate_command");
  // A small hairstyle without a mesh, and a pose track, in a project.
  const MeshData head = synthetic::make_head_bust();
  synthetic::HairParams p = synthetic::hair_params(synthetic::HairPreset::Straight);
  p.strands = 400;
  p.points_per_strand = 20;
  Scene scene;
  scene.add("Hair", std::make_shared<const StrandSetData>(synthetic::grow_hairstyle(head, p)));
  anim::MotionPresetParams nod = anim::motion_preset_params(anim::MotionPreset::Nod);
  nod.frames = 3;
  scene.add("Nod", std::make_shared<const PoseTrackData>(anim::make_motion_track(nod)));
  save_project(scene, dir / "hair.ssproj");
  nod.frames = 6;
  anim::write_pose_track(dir / "nod.csv", anim::make_motion_track(nod));

  Outcome r =
      simulate({"--project", (dir / "hair.ssproj").string(), "--track", (dir / "nod.csv").string(),
                "--frames", "3", "--out", (dir / "project").string(), "--guides", "40"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("strand set 'Hair'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("collides with nothing"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "project" / "frame_0002.hair"));

  r = simulate({"--project", (dir / "hair.ssproj").string(), "--track", "project", "--frames", "5",
                "--out", (dir / "own").string(), "--guides", "40"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("3 frames for 5 asked; the last pose is held"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "own" / "frame_0004.hair"));
}

TEST(SimulateCommand, UsageErrorsExitTwo) {
  const std::string out = (test::output_dir("simulate_command") / "never").string();
  const std::vector<std::vector<std::string>> bad = {
      {"--track", "shake", "--frames", "2", "--out", out},
      {"--demo", "wavy", "--project", "p.ssproj", "--track", "shake", "--frames", "2", "--out",
       out},
      {"--demo", "wavy", "--frames", "2", "--out", out},
      {"--demo", "wavy", "--track", "spin", "--frames", "2", "--out", out},
      {"--demo", "wavy", "--track", "shake", "--out", out},
      {"--demo", "wavy", "--track", "shake", "--frames", "0", "--out", out},
      {"--demo", "wavy", "--track", "shake", "--frames", "2"},
      {"--demo", "bald", "--track", "shake", "--frames", "2", "--out", out},
      {"--demo", "wavy", "--track", "track.csv", "--amplitude", "1", "--frames", "2", "--out", out},
      {"--demo", "wavy", "--track", "project", "--frames", "2", "--out", out},
      {"--demo", "wavy", "--track", "shake", "--frames", "2", "--out", out, "--format", "txt"},
      {"--demo", "wavy", "--track", "shake", "--frames", "2", "--out", out, "--pivot", "1,2"},
      {"--demo", "wavy", "--track", "shake", "--frames", "2", "--out", out, "--substeps", "0"},
      {"--demo", "wavy", "--track", "shake", "--frames", "2", "--out", out, "--bogus"},
      {"--demo", "wavy", "--track", "shake", "--frames", "2", "--out", out, "--driver", "magic"},
      {"--demo", "wavy", "--track", "shake", "--frames", "2", "--out", out, "--driver", "learned"},
      {"--demo", "wavy", "--track", "shake", "--frames", "2", "--out", out, "--model", "m.bin"}};
  for (const auto& args : bad) {
    const Outcome r = simulate(args);
    EXPECT_EQ(r.code, 2) << args[1] << " " << args[3] << ": " << r.err;
    EXPECT_NE(r.err.find("strand-studio simulate:"), std::string::npos) << r.err;
  }
  const Outcome help = simulate({"--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--track"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
}

TEST(SimulateCommand, BadFilesExitOneNamingTheFile) {
  const fs::path dir = test::output_dir("simulate_command");
  const std::string out = (dir / "never").string();
  write_file_atomic(dir / "nan.csv", "frame,qw,qx,qy,qz\n0,1,0,0,0\n1,nan,0,0,0\n");
  Outcome r = simulate({"--demo", "wavy", "--track", (dir / "nan.csv").string(), "--frames", "2",
                        "--out", out, "--guides", "50"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("nan.csv:3: column qw is NaN"), std::string::npos) << r.err;
  r = simulate({"--project", (dir / "missing.ssproj").string(), "--track", "nod", "--frames", "2",
                "--out", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("missing.ssproj"), std::string::npos) << r.err;
  Scene empty;
  save_project(empty, dir / "empty.ssproj");
  r = simulate({"--project", (dir / "empty.ssproj").string(), "--track", "nod", "--frames", "2",
                "--out", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no strand set with strands"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

Outcome train(const std::vector<std::string>& args) {
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  Outcome r;
  r.code = run_train_dynamics(args);
  r.out = testing::internal::GetCapturedStdout();
  r.err = testing::internal::GetCapturedStderr();
  return r;
}

TEST(SimulateCommand, TrainDynamicsThenLearnedAndRigidDrivers) {
  const fs::path dir = test::output_dir("simulate_command") / "learned";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path model = dir / "model.ssinertial";
  const fs::path train_report = dir / "train.json";
  Outcome r = train({"--demo",
                     "straight",
                     "--out",
                     model.string(),
                     "--report",
                     train_report.string(),
                     "--guides",
                     "100",
                     "--training-guides",
                     "12",
                     "--tracks",
                     "1",
                     "--frames",
                     "20",
                     "--epochs",
                     "3",
                     "--batches",
                     "20",
                     "--hidden",
                     "16,16"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("held-out error against the simulator"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("learned driver"), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(model));
  const nlohmann::json t = read_json(train_report);
  EXPECT_EQ(t["guides"], 100);
  EXPECT_EQ(t["training_guides"], 12);
  EXPECT_EQ(t["steps"], 60);
  EXPECT_EQ(t["held_out_frames"], 4 * 19);
  EXPECT_GT(t["rigid_mean_error_m"].get<double>(), 0.0);
  EXPECT_GT(t["learned_ms_per_frame"].get<double>(), 0.0);

  for (const char* driver : {"learned", "rigid"}) {
    SCOPED_TRACE(driver);
    const fs::path out = dir / driver;
    const fs::path report = dir / (std::string(driver) + ".json");
    std::vector<std::string> args = {"--demo",   "straight", "--track",  "nod",
                                     "--frames", "3",        "--out",    out.string(),
                                     "--guides", "100",      "--report", report.string(),
                                     "--driver", driver,     "--format", "data"};
    if (std::string(driver) == "learned") {
      args.push_back("--model");
      args.push_back(model.string());
    }
    r = simulate(args);
    ASSERT_EQ(r.code, 0) << r.err << r.out;
    EXPECT_NE(r.out.find(std::string("(") + driver + ")"), std::string::npos) << r.out;
    EXPECT_TRUE(fs::exists(out / "frame_0002.data"));
    const nlohmann::json j = read_json(report);
    EXPECT_EQ(j["driver"], driver);
    EXPECT_EQ(j["max_root_error_m"].get<double>(), 0.0);
    EXPECT_LT(j["max_segment_length_error"].get<double>(), 1e-3);
  }

  // A model file cut short is refused, naming the file.
  const fs::path cut = dir / "cut.ssinertial";
  {
    std::ifstream in(model, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  r = simulate({"--demo", "straight", "--track", "nod", "--frames", "2", "--out",
                (dir / "never").string(), "--driver", "learned", "--model", cut.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(cut.string()), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "never"));
  // Usage errors of train-dynamics.
  EXPECT_EQ(train({"--demo", "straight"}).code, 2);
  EXPECT_EQ(train({"--demo", "straight", "--out", model.string(), "--hidden", "0"}).code, 2);
  EXPECT_EQ(train({"--demo", "straight", "--out", model.string(), "--track-files", "a.csv"}).code,
            2);
}

}  // namespace
}  // namespace ss::cli
