// Screenshot regression through the command line, as a user's CI job runs it:
// `snapshot --compare`, `compare --tolerance`, their thresholds, diff images and exit codes
// (0 agrees, 1 differs, 2 anything went wrong).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "app/cli/cli.hpp"
#include "core/io/png_image.hpp"
#include "support/captured_run.hpp"
#include "support/test_paths.hpp"

namespace ss {
namespace {

namespace fs = std::filesystem;

constexpr int kSize = 256;
// Pixels per metre at 1 m from an orbit camera (fov_y 0.7 rad) in a kSize-tall picture.
const double kPixelsPerMetre = 0.5 * kSize / std::tan(0.35);

std::string studio() {
  return test::shell_quote(test::studio_binary().string());
}

std::string q(const fs::path& p) {
  return test::shell_quote(p.string());
}

fs::path dir() {
  return test::own_output_dir("cli_regression");
}

// A dark picture with a one-pixel-wide vertical grey line at column x.
fs::path line_png(const std::string& name, int x, int width = kSize, int height = kSize) {
  Image8 im{width, height, 3, {}};
  im.pixels.assign(im.expected_size(), 40);
  for (int y = 0; y < height; ++y)
    for (int c = 0; c < 3; ++c) im.pixels[(static_cast<std::size_t>(y) * width + x) * 3 + c] = 200;
  const fs::path p = dir() / name;
  write_png(p, im);
  return p;
}

// Strands as OBJ polylines: two long ones at x = +-0.25 m fix the scene's bounds (so the orbit
// target stays put), and a 0.3 m vertical strand at x = shift_px pixels right of the centre,
// half a pixel in so it covers pixel centres.
fs::path strand_obj(const std::string& name, double shift_px) {
  const fs::path p = dir() / name;
  std::ofstream out(p);
  int first = 1;
  const auto strand = [&](double x, double y0, double y1, int points) {
    for (int i = 0; i < points; ++i)
      out << "v " << x << " " << y0 + (y1 - y0) * i / (points - 1) << " 0\n";
    out << "l";
    for (int i = 0; i < points; ++i) out << " " << first + i;
    out << "\n";
    first += points;
  };
  strand(-0.25, -0.25, 0.25, 6);
  strand(0.25, -0.25, 0.25, 6);
  strand((0.5 + shift_px) / kPixelsPerMetre, -0.15, 0.15, 7);
  return p;
}

std::string snapshot_of(const fs::path& obj) {
  return studio() + " snapshot --import " + q(obj) + " --orbit 0,0,1 --size 256x256 --no-ui";
}

// Red pixels of a diff image, the differing ones.
int red_pixels(const fs::path& diff) {
  const Image8 im = read_png8(diff);
  int n = 0;
  for (std::size_t i = 0; i + 2 < im.pixels.size(); i += im.channels)
    n += im.pixels[i] == 255 && im.pixels[i + 1] == 0 && im.pixels[i + 2] == 0;
  return n;
}

test::Outcome run(const std::vector<std::string>& words) {
  return test::run_captured(cli::run, words);
}

TEST(CliRegression, SnapshotRenderedAgainMatchesItsGolden) {
  const fs::path golden = dir() / "curly.png", again = dir() / "curly_again.png";
  const std::string render =
      studio() + " snapshot --demo curly --orbit 30,10,1.2 --size 256x256 --no-ui";
  ASSERT_EQ(test::run_command(render + " --out " + q(golden)).exit_code, 0);
  fs::remove(dir() / "curly_again.diff.png");
  const auto r = test::run_command(render + " --compare " + q(golden) + " --out " + q(again));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(golden.string() + ": matches: 0.000 % of pixels beyond 8/255 (0 pixels; "
                                            "allowed 0.010 %), max difference 0"),
            std::string::npos)
      << r.output;
  // Written as without --compare; no diff when the check passes and --diff was not asked for.
  EXPECT_EQ(read_png8(again).width, kSize);
  EXPECT_FALSE(fs::exists(dir() / "curly_again.diff.png"));
}

TEST(CliRegression, StrandMovedByTwoPixelsFails) {
  const fs::path golden = dir() / "strand.png", out = dir() / "moved.png";
  const fs::path diff = dir() / "moved.diff.png";
  ASSERT_EQ(
      test::run_command(snapshot_of(strand_obj("strand.obj", 0)) + " --out " + q(golden)).exit_code,
      0);
  // The same strand rendered again passes, without --out.
  auto r = test::run_command(snapshot_of(strand_obj("strand.obj", 0)) + " --compare " + q(golden));
  EXPECT_EQ(r.exit_code, 0) << r.output;

  fs::remove(diff);
  r = test::run_command(snapshot_of(strand_obj("moved.obj", 2)) + " --compare " + q(golden) +
                        " --out " + q(out));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(": differs: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("beyond 8/255"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("wrote " + diff.string()), std::string::npos) << r.output;
  // The strand is about 105 px long on screen: it leaves one column and covers another.
  const int red = red_pixels(diff);
  EXPECT_GT(red, 150) << r.output;
  EXPECT_LT(red, 260) << r.output;
}

TEST(CliRegression, LineMovedByTwoPixelsFailsAndWritesTheDiff) {
  const fs::path a = line_png("line_a.png", 100), b = line_png("line_b.png", 102);
  const fs::path diff = dir() / "line.diff.png";
  fs::remove(diff);
  auto r = run({"compare", a.string(), b.string(), "--tolerance", "8", "--diff", diff.string()});
  EXPECT_EQ(r.code, 1) << r.err;
  // 2 columns of 256 pixels out of 256 x 256.
  EXPECT_NE(r.out.find(a.string() + ": differs: 0.781 % of pixels beyond 8/255 (512 pixels; "
                                    "allowed 0.010 %), max difference 160"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(red_pixels(diff), 512);
  // The area threshold, with or without its percent sign.
  EXPECT_EQ(run({"compare", a.string(), b.string(), "--tolerance", "8,1%"}).code, 0);
  EXPECT_EQ(run({"compare", a.string(), b.string(), "--tolerance", "8,0.5"}).code, 1);
  // The pixel threshold: the line changes channels by 160.
  r = run({"compare", a.string(), b.string(), "--tolerance", "160,0"});
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("matches: 0.000 % of pixels beyond 160/255"), std::string::npos) << r.out;
  EXPECT_EQ(run({"compare", a.string(), b.string(), "--tolerance", "159,0"}).code, 1);
}

TEST(CliRegression, CompareKeepsItsExitStatusWithoutTolerance) {
  const fs::path a = line_png("keep_a.png", 10), b = line_png("keep_b.png", 12);
  const fs::path diff = dir() / "keep.diff.png";
  fs::remove(diff);
  // --diff alone writes the picture and leaves the status to PSNR and SSIM as before.
  auto r = run({"compare", a.string(), b.string(), "--diff", diff.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("PSNR"), std::string::npos) << r.out;
  EXPECT_EQ(red_pixels(diff), 512);
  EXPECT_EQ(run({"compare", a.string(), a.string(), "--tolerance", "0,0"}).code, 0);
  // An unreadable image: 1 as before, 2 when checking, so 1 means only "differs".
  const std::string missing = (dir() / "missing.png").string();
  EXPECT_EQ(run({"compare", a.string(), missing}).code, 1);
  r = run({"compare", missing, a.string(), "--tolerance", "8"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("missing.png"), std::string::npos) << r.err;
  r = run({"compare", a.string(), b.string(), "--tolerance", "8", "--mask", a.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--mask"), std::string::npos) << r.err;
}

TEST(CliRegression, BadTolerancesAreUsageErrors) {
  const fs::path a = line_png("tol.png", 5);
  for (const char* bad :
       {"", "abc", "8.5", "-1", "256", "8,", "8,x", "8,-1", "8,101%", "8,1,2", "8,1%%"}) {
    const auto r = run({"compare", a.string(), a.string(), "--tolerance", bad});
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_EQ(r.err.rfind("strand-studio compare: --tolerance: ", 0), 0u) << bad << ": " << r.err;
    const auto s = run({"snapshot", "--demo", "wavy", "--compare", a.string(), "--tolerance", bad});
    EXPECT_EQ(s.code, 2) << bad;
    EXPECT_NE(s.err.find("--tolerance"), std::string::npos) << bad << ": " << s.err;
  }
  for (const std::vector<std::string>& words :
       {std::vector<std::string>{"snapshot", "--demo", "wavy", "--out", "x.png", "--tolerance",
                                 "8"},
        {"snapshot", "--demo", "wavy", "--out", "x.png", "--diff", "d.png"},
        {"snapshot", "--demo", "wavy", "--compare", a.string(), "--out", a.string()},
        {"snapshot", "--demo", "wavy"}}) {
    const auto r = run(words);
    EXPECT_EQ(r.code, 2) << words.back() << ": " << r.err;
    EXPECT_EQ(test::line_count(r.err), 1) << r.err;
  }
}

TEST(CliRegression, GoldenProblemsAreErrorsNamingTheFile) {
  const fs::path golden = line_png("small_golden.png", 3, 64, 48);
  // Sizes are checked before rendering, and after comparing for compare.
  auto r = test::run_command(studio() + " snapshot --demo wavy --size 256x256 --no-ui --compare " +
                             q(golden));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(golden.string() + ": the golden is 64x48, the picture 256x256"),
            std::string::npos)
      << r.output;
  const fs::path big = line_png("big.png", 3);
  const auto c = run({"compare", golden.string(), big.string(), "--tolerance", "8"});
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.err.find("small_golden.png"), std::string::npos) << c.err;

  const fs::path garbage = dir() / "garbage.png";
  std::ofstream(garbage) << "not a png";
  for (const fs::path& bad : {garbage, dir() / "absent.png"}) {
    r = test::run_command(studio() + " snapshot --demo wavy --size 64x48 --compare " + q(bad));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(test::line_count(r.output), 1) << r.output;
    EXPECT_NE(r.output.find(bad.string()), std::string::npos) << r.output;
  }
  // A scene that cannot be rendered is an error too, not "differs".
  r = test::run_command(studio() + " snapshot --project " + q(dir() / "absent.ssproj") +
                        " --size 64x48 --compare " + q(golden));
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

}  // namespace
}  // namespace ss
