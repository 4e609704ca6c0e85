// `strand-studio tof-sim` run as a program: the folder it writes loads back with its truth,
// --help, usage errors exit 2 and write failures exit 1, each with one line.
#include "core/io/atomic_file.hpp"
#include "core/scan/tof_capture_io.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace fs = std::filesystem;

namespace ss {
namespace {

test::CommandResult tof_sim(const std::string& args) {
  return test::run_command(test::shell_quote(test::studio_binary().string()) + " tof-sim " + args);
}

TEST(TofSimCommand, WritesALoadableCapture) {
  const fs::path out = test::absent_output_path("tof_sim_command", "scan");
  const auto r = tof_sim("--out " + test::shell_quote(out.string()) +
                         " --views 2 --frames 3 --seed 5 --style wavy");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(
      r.output.find("wrote " + out.string() + " (2 views x 3 frames of 176x144, wavy, seed 5"),
      std::string::npos)
      << r.output;
  EXPECT_EQ(test::line_count(r.output), 1) << r.output;
  for (const char* file : {"capture.json", "view_00/intrinsics.json", "view_01/depth_0002.png",
                           "view_01/amplitude_0002.png", "truth/surface.ply", "truth/poses.json"})
    EXPECT_TRUE(fs::is_regular_file(out / file)) << file;
  EXPECT_FALSE(fs::exists(out / "view_02"));
  EXPECT_FALSE(fs::exists(out / "view_00" / "depth_0003.png"));

  const auto meta = nlohmann::json::parse(read_file_bytes(out / "capture.json"));
  EXPECT_EQ(meta["format"], scan::kTofCaptureFormat);
  EXPECT_EQ(meta["views"], nlohmann::json::array({"view_00", "view_01"}));

  const scan::TofCapture capture = scan::load_tof_capture(out);
  ASSERT_EQ(capture.views.size(), 2u);
  EXPECT_EQ(capture.views[1].frames.size(), 3u);
  EXPECT_EQ(capture.views[0].intrinsics.width, 176);
  ASSERT_TRUE(capture.truth.has_value());
  EXPECT_EQ(capture.truth->world_to_camera.size(), 2u);
  EXPECT_GT(capture.truth->surface.count_label(RegionLabel::Hair), 100u);
  // The person is in front of the camera, at about 1.3 m.
  std::size_t near = 0;
  for (float d : capture.views[0].frames[0].depth_m) near += d > 1.0f && d < 1.6f;
  EXPECT_GT(near, 3000u);
}

TEST(TofSimCommand, Help) {
  const auto r = tof_sim("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("usage: strand-studio tof-sim --out DIR"), std::string::npos) << r.output;
  for (const char* option : {"--seed", "--views", "--frames", "--style"})
    EXPECT_NE(r.output.find(option), std::string::npos) << option;
  // Listed among the subcommands.
  const auto main_help =
      test::run_command(test::shell_quote(test::studio_binary().string()) + " --help");
  EXPECT_NE(main_help.output.find("tof-sim"), std::string::npos) << main_help.output;
}

TEST(TofSimCommand, UsageErrorsExitTwoWithOneLine) {
  const fs::path out = test::absent_output_path("tof_sim_command", "usage");
  const std::string o = "--out " + test::shell_quote(out.string());
  for (const std::string& args :
       {std::string(""), std::string("--views 2"), o + " --views 0", o + " --frames many",
        o + " --style bald", o + " --bogus", std::string("--out")}) {
    const auto r = tof_sim(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_EQ(test::line_count(r.output), 1) << args << ": " << r.output;
    EXPECT_NE(r.output.find("strand-studio tof-sim: "), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(TofSimCommand, WriteFailureExitsOneNamingTheFile) {
  const fs::path dir = test::absent_output_path("tof_sim_command", "failure");
  fs::create_directories(dir);
  const fs::path file = dir / "not_a_folder";
  write_file_atomic(file, std::string("x"));
  const auto r = tof_sim("--out " + test::shell_quote(file.string()) + " --views 1 --frames 1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(test::line_count(r.output), 1) << r.output;
  EXPECT_NE(r.output.find(file.string()), std::string::npos) << r.output;
}

}  // namespace
}  // namespace ss
