// Tests of `strand-studio compare` through run_compare: identical images, a known offset, a
// mask, the JSON output, and exit codes for bad usage and unreadable or mismatched images.
#include "app/cli/compare_command.hpp"

#include "core/io/png_image.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include "support/captured_run.hpp"

#include <cmath>
#include <fstream>

namespace ss::cli {
namespace {

namespace fs = std::filesystem;

using test::Outcome;

Outcome compare(const std::vector<std::string>& args) {
  return test::run_captured(run_compare, args);
}

fs::path png(const std::string& name, int w, int h, int c, std::uint8_t base, int step) {
  Image8 im;
  im.width = w;
  im.height = h;
  im.channels = c;
  im.pixels.resize(im.expected_size());
  for (std::size_t i = 0; i < im.pixels.size(); ++i)
    im.pixels[i] = static_cast<std::uint8_t>(base + (i * static_cast<std::size_t>(step)) % 100);
  const fs::path p = test::output_dir("compare_command") / name;
  write_png(p, im);
  return p;
}

TEST(CompareCommand, PrintsPsnrAndSsim) {
  const fs::path a = png("a.png", 32, 24, 3, 20, 7);
  const fs::path b = png("b.png", 32, 24, 3, 30, 7);  // a + 10 everywhere
  Outcome r = compare({a.string(), a.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("PSNR inf dB"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("SSIM 1.000000"), std::string::npos) << r.out;
  const fs::path json = test::output_dir("compare_command") / "ab.json";
  r = compare({a.string(), b.string(), "--json", json.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  char want[64];
  std::snprintf(want, sizeof(want), "PSNR %.4f dB", 20 * std::log10(25.5));
  EXPECT_NE(r.out.find(want), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("768 pixels compared on R, G, B"), std::string::npos) << r.out;
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_NEAR(j["psnr_db"].get<double>(), 20 * std::log10(25.5), 1e-9);
  EXPECT_EQ(j["pixels"], 768);
  // A mask of the left half, and luminance.
  const fs::path m = png("mask.png", 32, 24, 1, 0, 0);
  Image8 mask = read_png8(m);
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 16; ++x) mask.pixels[y * 32 + x] = 255;
  write_png(m, mask);
  r = compare({a.string(), b.string(), "--mask", m.string(), "--luminance"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("384 pixels compared on luminance"), std::string::npos) << r.out;
}

TEST(CompareCommand, ErrorsAndUsage) {
  const fs::path a = png("c.png", 32, 24, 3, 20, 7);
  const fs::path small = png("small.png", 30, 24, 3, 20, 7);
  EXPECT_EQ(compare({a.string()}).code, 2);
  EXPECT_EQ(compare({a.string(), "b.txt"}).code, 2);
  EXPECT_EQ(compare({a.string(), a.string(), "--mask", "m.txt"}).code, 2);
  EXPECT_EQ(compare({a.string(), a.string(), "--bogus"}).code, 2);
  EXPECT_EQ(compare({"--help"}).code, 0);
  Outcome r = compare({a.string(), (test::output_dir("compare_command") / "missing.png").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("missing.png"), std::string::npos) << r.err;
  r = compare({a.string(), small.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("differ in size"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("small.png"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace ss::cli
