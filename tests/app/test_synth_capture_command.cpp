// `strand-studio synth-capture` through run_synth_capture: outputs, options, exit codes.
#include "app/cli/synth_capture_command.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/colmap_model.hpp"
#include "core/io/hair_file.hpp"
#include "core/io/png_image.hpp"
#include "support/captured_run.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace fs = std::filesystem;

namespace ss {
namespace {

using test::Outcome;

Outcome synth_capture(const std::vector<std::string>& args) {
  return test::run_captured(cli::run_synth_capture, args);
}

TEST(SynthCaptureCommand, WritesTheFolder) {
  const fs::path out = test::absent_output_path("synth_capture_command", "wavy");
  const Outcome r = synth_capture({"--out", out.string(), "--views", "3", "--size", "80x64",
                                   "--style", "wavy", "--seed", "7", "--strands", "250"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote " + out.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 views of 80x64, wavy, seed 7, 250 strands"), std::string::npos) << r.out;
  EXPECT_EQ(test::line_count(r.out), 1) << r.out;
  // Progress on stderr (not a terminal here: a line per tenth).
  EXPECT_NE(r.err.find("100%"), std::string::npos) << r.err;

  const ColmapModel model = read_colmap_model(out / "sparse" / "0", out / "images");
  ASSERT_EQ(model.rig.cameras.size(), 3u);
  for (const Camera& c : model.rig.cameras) {
    EXPECT_EQ(c.width, 80);
    EXPECT_EQ(c.height, 64);
    const Image8 image = read_png8(c.image_path);
    EXPECT_EQ(image.width, 80);
    EXPECT_EQ(image.height, 64);
    EXPECT_EQ(read_png8(out / "masks" / "hair" / c.name).channels, 1);
    EXPECT_EQ(read_png8(out / "masks" / "body" / c.name).channels, 1);
  }
  EXPECT_EQ(read_hair_file(out / "strands.hair").hair_count, 250u);
  EXPECT_TRUE(fs::is_regular_file(out / "head.obj"));
  const auto meta = nlohmann::json::parse(read_file_bytes(out / "capture.json"));
  EXPECT_EQ(meta["style"], "wavy");
  EXPECT_EQ(meta["seed"], 7);
  EXPECT_EQ(meta["views"], 3);
  EXPECT_EQ(meta["size"], nlohmann::json::array({80, 64}));
}

TEST(SynthCaptureCommand, Defaults) {
  // Everything but the size and strand count at its default: 32 views, straight, seed 1.
  const fs::path out = test::absent_output_path("synth_capture_command", "defaults");
  const Outcome r = synth_capture({"--out", out.string(), "--size", "24x16", "--strands", "40"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto meta = nlohmann::json::parse(read_file_bytes(out / "capture.json"));
  EXPECT_EQ(meta["views"], 32);
  EXPECT_EQ(meta["style"], "straight");
  EXPECT_EQ(meta["seed"], 1);
  EXPECT_TRUE(fs::is_regular_file(out / "images" / "view_031.png"));
  const auto options = cli::synth_capture_options();
  for (const char* name : {"out", "views", "size", "style", "seed", "help"}) {
    bool found = false;
    for (const auto& o : options) found |= o.name == name;
    EXPECT_TRUE(found) << name;
  }
}

TEST(SynthCaptureCommand, Help) {
  const Outcome r = synth_capture({"--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find(cli::kSynthCaptureUsage), std::string::npos);
  EXPECT_NE(r.out.find(cli::kSynthCaptureSummary), std::string::npos);
  EXPECT_NE(r.out.find("--style"), std::string::npos);
}

TEST(SynthCaptureCommand, UsageErrorsExitTwoWithOneLine) {
  const std::string out = test::absent_output_path("synth_capture_command", "usage").string();
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{{},
                                             {"--views", "4"},
                                             {"--out", out, "--views", "0"},
                                             {"--out", out, "--views", "many"},
                                             {"--out", out, "--views", "10001"},
                                             {"--out", out, "--size", "64"},
                                             {"--out", out, "--size", "0x64"},
                                             {"--out", out, "--size", "64x20000"},
                                             {"--out", out, "--style", "bald"},
                                             {"--out", out, "--seed", "-1"},
                                             {"--out", out, "--seed", "x"},
                                             {"--out", out, "--strands", "0"},
                                             {"--out", out, "--bogus"},
                                             {"--out", out, "extra"},
                                             {"--out"}}) {
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    const Outcome r = synth_capture(args);
    EXPECT_EQ(r.code, 2) << joined << ": " << r.err;
    EXPECT_EQ(test::line_count(r.err), 1) << joined << ": " << r.err;
    EXPECT_NE(r.err.find("strand-studio synth-capture: "), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << joined;
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(SynthCaptureCommand, WriteFailureExitsOneNamingTheFile) {
  const fs::path dir = test::absent_output_path("synth_capture_command", "failure");
  fs::create_directories(dir);
  const fs::path file = dir / "not_a_folder";
  write_file_atomic(file, std::string("x"));
  Outcome r = synth_capture({"--out", file.string(), "--views", "1", "--size", "16x16"});
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(test::line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
  // A folder where the capture's images/ should go is a file.
  const fs::path blocked = dir / "blocked";
  fs::create_directories(blocked);
  write_file_atomic(blocked / "images", std::string("x"));
  r = synth_capture(
      {"--out", blocked.string(), "--views", "1", "--size", "16x16", "--strands", "10"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find((blocked / "images").string()), std::string::npos) << r.err;
}

}  // namespace
}  // namespace ss
