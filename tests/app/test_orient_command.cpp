// `strand-studio orient` through run_orient: outputs, skipping, bad files, exit codes.
#include "app/cli/orient_command.hpp"
#include "core/io/image_file.hpp"
#include "core/io/orientation_map_file.hpp"
#include "core/io/png_image.hpp"
#include "core/orientation/orientation_map.hpp"
#include "support/captured_run.hpp"
#include "support/damaged_png.hpp"
#include "support/stripe_photo.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

namespace fs = std::filesystem;

namespace ss {
namespace {

using test::Outcome;

Outcome orient(const std::vector<std::string>& args) {
  return test::run_captured(cli::run_orient, args);
}

void spit(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

int lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

TEST(OrientCommand, FolderWithMasksAndBadFiles) {
  const fs::path dir = test::fresh_output_dir("orient_command", "folder");
  const fs::path images = dir / "images", masks = dir / "masks", out = dir / "out";
  fs::create_directories(images);
  fs::create_directories(masks);
  write_png(images / "a.png", test::stripe_photo(48, 40, 30.0));
  write_png(images / "b.png", test::stripe_photo(40, 32, 120.0));
  write_png(images / "e.png", test::stripe_photo(20, 20, 0.0));
  spit(images / "c.txt", "notes");
  spit(images / "d.jpg", "not a jpeg");
  spit(images / ".hidden.png", "ignored");
  fs::create_directories(images / "sub");
  Image8 mask{48, 40, 1, std::vector<std::uint8_t>(48 * 40, 255)};
  for (int x = 0; x < 48; ++x) mask.pixels[x] = 0;  // top row outside
  write_png(masks / "a.png", mask);
  write_png(masks / "e.png", Image8{21, 20, 1, std::vector<std::uint8_t>(420, 255)});

  const Outcome r = orient({"--images", images.string(), "--masks", masks.string(), "--out",
                            out.string(), "--threads", "2"});
  EXPECT_EQ(r.code, 1) << r.err;
  // One error line per bad input, naming it; b has no mask and says so.
  EXPECT_NE(r.err.find((images / "c.txt").string() + ": not an image file"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find((images / "d.jpg").string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((masks / "e.png").string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("21x20"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no mask b.png"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 4) << r.err;
  EXPECT_EQ(r.err.find("hidden"), std::string::npos);
  EXPECT_NE(r.out.find("2 written, 0 skipped (outputs exist), 3 failed"), std::string::npos)
      << r.out;
  for (const char* stem : {"a", "b"}) {
    EXPECT_TRUE(fs::exists(out / "orientation" / (std::string(stem) + ".png"))) << stem;
    EXPECT_TRUE(fs::exists(out / "variance" / (std::string(stem) + ".tiff"))) << stem;
    EXPECT_TRUE(fs::exists(out / "preview" / (std::string(stem) + ".png"))) << stem;
  }
  for (const char* stem : {"c", "d", "e"})
    EXPECT_FALSE(fs::exists(out / "orientation" / (std::string(stem) + ".png"))) << stem;

  // The files hold what the library computes, the mask applied.
  const OrientationMap a =
      read_orientation_map(out / "orientation" / "a.png", out / "variance" / "a.tiff");
  const MaskImage m = read_mask_image(masks / "a.png");
  OrientationOptions o;
  o.mask = &m;
  const OrientationMap expected = compute_orientation_map(read_rgb_image(images / "a.png"), o);
  EXPECT_EQ(a.bins, expected.bins);
  EXPECT_EQ(a.variance, expected.variance);
  EXPECT_EQ(a.variance[3], kMaskedVariance);
  EXPECT_EQ(a.bins[20 * 48 + 24], 30);
  const Image8 preview = read_png8(out / "preview" / "a.png");
  EXPECT_EQ(preview.channels, 3);
  EXPECT_EQ(preview.pixels[0] + preview.pixels[1] + preview.pixels[2], 0);

  // Again: finished inputs are skipped, the bad ones fail again.
  const auto stamp = fs::last_write_time(out / "orientation" / "a.png");
  const Outcome again =
      orient({"--images", images.string(), "--masks", masks.string(), "--out", out.string()});
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.out.find("0 written, 2 skipped"), std::string::npos) << again.out;
  EXPECT_EQ(fs::last_write_time(out / "orientation" / "a.png"), stamp);
  // A missing output makes an input unfinished.
  fs::remove(out / "preview" / "b.png");
  const Outcome partial = orient({"--images", images.string(), "--out", out.string()});
  // b is redone and e, whose mask no longer applies, succeeds.
  EXPECT_NE(partial.out.find("2 written, 1 skipped"), std::string::npos) << partial.out;
  EXPECT_TRUE(fs::exists(out / "preview" / "b.png"));
}

// A mask whose image data is damaged: one line naming it in the studio's words, and nothing
// from libpng.
TEST(OrientCommand, DamagedMaskIsOneLine) {
  const fs::path dir = test::fresh_output_dir("orient_command", "damaged");
  const fs::path images = dir / "images", masks = dir / "masks";
  fs::create_directories(images);
  fs::create_directories(masks);
  write_png(images / "a.png", test::stripe_photo(48, 40, 30.0));
  Image8 mask{48, 40, 1, std::vector<std::uint8_t>(48 * 40, 255)};
  for (std::size_t i = 0; i < mask.pixels.size(); i += 7) mask.pixels[i] = 0;
  write_png(masks / "a.png", mask);
  test::damage_png_image_data(masks / "a.png");
  const Outcome r = orient(
      {"--images", images.string(), "--masks", masks.string(), "--out", (dir / "out").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err.find("libpng error"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find((masks / "a.png").string() + "@"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(": the compressed PNG image data is damaged (libpng: IDAT: "),
            std::string::npos)
      << r.err;
}

TEST(OrientCommand, SingleImageForceAndSuccess) {
  const fs::path dir = test::fresh_output_dir("orient_command", "single");
  write_png(dir / "photo.png", test::stripe_photo(32, 24, 90.0));
  const fs::path out = dir / "out";
  const Outcome r = orient({"--image", (dir / "photo.png").string(), "--out", out.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(lines(r.err), 0) << r.err;
  EXPECT_NE(r.out.find("1 written"), std::string::npos);
  EXPECT_EQ(read_orientation_png(out / "orientation" / "photo.png").bins[12 * 32 + 16], 90);
  const Outcome skip = orient({"--image", (dir / "photo.png").string(), "--out", out.string()});
  EXPECT_EQ(skip.code, 0);
  EXPECT_NE(skip.out.find("1 skipped"), std::string::npos);
  const Outcome force =
      orient({"--image", (dir / "photo.png").string(), "--out", out.string(), "--force"});
  EXPECT_EQ(force.code, 0);
  EXPECT_NE(force.out.find("1 written"), std::string::npos);
  // A missing single image is a failed input, not a usage error.
  const Outcome missing = orient({"--image", (dir / "nope.png").string(), "--out", out.string()});
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("nope.png"), std::string::npos);
  // Two inputs with one stem would write the same outputs.
  fs::create_directories(dir / "twins");
  write_png(dir / "twins" / "x.png", test::stripe_photo(16, 16, 0.0));
  write_png(dir / "twins" / "x.bmp", test::stripe_photo(16, 16, 0.0));
  const Outcome twins = orient({"--images", (dir / "twins").string(), "--out", out.string()});
  EXPECT_EQ(twins.code, 1);
  EXPECT_NE(twins.err.find("same name"), std::string::npos) << twins.err;
}

TEST(OrientCommand, UsageErrors) {
  const fs::path dir = test::fresh_output_dir("orient_command", "usage");
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"--out", dir.string()},
           {"--images", dir.string()},
           {"--images", dir.string(), "--image", "a.png", "--out", dir.string()},
           {"--images", (dir / "none").string(), "--out", dir.string()},
           {"--images", dir.string(), "--masks", (dir / "none").string(), "--out", dir.string()},
           {"--images", dir.string(), "--out", dir.string(), "--threads", "-1"},
           {"--images", dir.string(), "--out", dir.string(), "--threads", "two"},
           {"--images", dir.string(), "--out", dir.string(), "--bogus"},
           {"stray", "--images", dir.string(), "--out", dir.string()}}) {
    const Outcome r = orient(args);
    EXPECT_EQ(r.code, 2) << args.back() << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
  }
  const Outcome help = orient({"--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("usage: strand-studio orient"), std::string::npos);
  EXPECT_NE(help.out.find("--masks"), std::string::npos);
  // An empty folder is fine.
  fs::create_directories(dir / "empty");
  const Outcome empty =
      orient({"--images", (dir / "empty").string(), "--out", (dir / "o").string()});
  EXPECT_EQ(empty.code, 0);
}

}  // namespace
}  // namespace ss
