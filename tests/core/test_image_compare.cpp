#include "core/io/image_compare.hpp"
#include "core/io/png_image.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <optional>

namespace fs = std::filesystem;

namespace ss {
namespace {

Image8 gradient(int w, int h, int channels) {
  Image8 im{w, h, channels, {}};
  im.pixels.resize(im.expected_size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c)
        im.pixels[(static_cast<std::size_t>(y) * w + x) * channels + c] =
            static_cast<std::uint8_t>((x * 7 + y * 3 + c * 50) % 256);
  return im;
}

void add_to(Image8& im, int x, int y, int channel, int delta) {
  auto& v = im.pixels[(static_cast<std::size_t>(y) * im.width + x) * im.channels + channel];
  v = static_cast<std::uint8_t>(std::clamp(v + delta, 0, 255));
}

const std::uint8_t* diff_pixel(const ImageDiff& d, int x, int y) {
  return d.diff.pixels.data() + (static_cast<std::size_t>(y) * d.diff.width + x) * 3;
}

// Keeps SS_UPDATE_GOLDENS off for a test, whatever the caller's environment says.
struct NoGoldenUpdate {
  std::optional<std::string> old;
  NoGoldenUpdate() {
    if (const char* v = std::getenv("SS_UPDATE_GOLDENS")) old = v;
    ::unsetenv("SS_UPDATE_GOLDENS");
  }
  ~NoGoldenUpdate() {
    if (old) ::setenv("SS_UPDATE_GOLDENS", old->c_str(), 1);
  }
};

}  // namespace

TEST(ImageCompare, IdenticalImagesDoNotDiffer) {
  const Image8 a = gradient(20, 10, 3);
  const ImageDiff d = compare_images(a, a);
  EXPECT_TRUE(d.same_size);
  EXPECT_EQ(d.differing_pixels, 0u);
  EXPECT_EQ(d.differing_fraction, 0.0);
  EXPECT_EQ(d.max_channel_difference, 0);
  EXPECT_EQ(d.diff.width, 20);
  EXPECT_EQ(d.diff.channels, 3);
}

TEST(ImageCompare, CountsPixelsBeyondTheTolerance) {
  const Image8 expected = gradient(20, 10, 4);
  Image8 actual = expected;
  add_to(actual, 1, 1, 0, 5);    // within the default tolerance of 8
  add_to(actual, 2, 1, 1, 8);    // exactly at the tolerance: not different
  add_to(actual, 3, 1, 2, 9);    // beyond
  add_to(actual, 4, 2, 3, -40);  // alpha counts too
  add_to(actual, 5, 5, 0, 60);
  add_to(actual, 5, 5, 1, 60);  // two channels of one pixel: one pixel
  const ImageDiff d = compare_images(actual, expected);
  EXPECT_EQ(d.differing_pixels, 3u);
  EXPECT_DOUBLE_EQ(d.differing_fraction, 3.0 / 200.0);
  EXPECT_EQ(d.max_channel_difference, 60);
  EXPECT_EQ(compare_images(actual, expected, 0).differing_pixels, 5u);
  EXPECT_EQ(compare_images(actual, expected, 60).differing_pixels, 0u);

  // Red where different, a dimmed grey copy of `expected` elsewhere.
  const std::uint8_t* red = diff_pixel(d, 3, 1);
  EXPECT_EQ(red[0], 255);
  EXPECT_EQ(red[1], 0);
  EXPECT_EQ(red[2], 0);
  const std::uint8_t* grey = diff_pixel(d, 0, 0);
  const std::uint8_t* e = expected.pixels.data();
  const double luma = (0.299 * e[0] + 0.587 * e[1] + 0.114 * e[2]) * e[3] / 255.0;
  EXPECT_EQ(grey[0], static_cast<int>(std::lround(luma / 3)));
  EXPECT_EQ(grey[0], grey[1]);
  EXPECT_EQ(grey[1], grey[2]);
  EXPECT_LT(grey[0], 100);
}

TEST(ImageCompare, ComparesContentAcrossChannelCounts) {
  Image8 grey{3, 1, 1, {0, 128, 255}};
  Image8 rgb{3, 1, 3, {0, 0, 0, 128, 128, 128, 255, 255, 255}};
  EXPECT_EQ(compare_images(grey, rgb).differing_pixels, 0u);
  rgb.pixels[4] = 0;
  EXPECT_EQ(compare_images(grey, rgb).differing_pixels, 1u);
}

TEST(ImageCompare, DifferentSizesCompareOverTheUnion) {
  const Image8 big = gradient(10, 8, 3);
  Image8 small{6, 8, 3, {}};
  small.pixels.resize(small.expected_size());
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 6; ++x)
      for (int c = 0; c < 3; ++c)
        small.pixels[(y * 6 + x) * 3 + c] = big.pixels[(y * 10 + x) * 3 + c];
  const ImageDiff d = compare_images(small, big, 255);
  EXPECT_FALSE(d.same_size);
  EXPECT_EQ(d.differing_pixels, 4u * 8u);  // the columns only `big` covers, even at tolerance 255
  EXPECT_EQ(d.diff.width, 10);
  EXPECT_EQ(d.diff.height, 8);
  EXPECT_EQ(d.max_channel_difference, 255);
  EXPECT_EQ(diff_pixel(d, 9, 7)[0], 255);
  EXPECT_EQ(compare_images(Image8{}, big).differing_pixels, 80u);
}

TEST(ImageCompare, CheckPassesUpToTheAreaAndSaysWhatItMeasured) {
  const Image8 expected = gradient(10, 10, 3);
  Image8 actual = expected;
  add_to(actual, 1, 1, 0, 30);
  add_to(actual, 2, 2, 2, 9);
  // Two of 100 pixels beyond 8: exactly at a 2 % area, which still passes.
  ImageCheck c = check_images(actual, expected, {8, 0.02});
  EXPECT_TRUE(c.passed);
  EXPECT_EQ(
      c.summary,
      "matches: 2.000 % of pixels beyond 8/255 (2 pixels; allowed 2.000 %), max difference 30");
  c = check_images(actual, expected, {8, 0.01});
  EXPECT_FALSE(c.passed);
  EXPECT_EQ(c.summary.rfind("differs: 2.000 % of pixels beyond 8/255", 0), 0u) << c.summary;
  EXPECT_EQ(c.diff.diff.pixels, compare_images(actual, expected, 8).diff.pixels);
  EXPECT_TRUE(check_images(actual, expected, {9, 0.01}).passed);
  c = check_images(gradient(9, 10, 3), expected, {255, 1.0});
  EXPECT_FALSE(c.passed);
  EXPECT_EQ(c.summary, "differs: size 9x10, expected 10x10");
}

TEST(ImageCompare, GoldenMismatchWritesActualExpectedAndDiff) {
  NoGoldenUpdate guard;
  const fs::path dir = test::fresh_output_dir("image_compare", "mismatch");
  const fs::path golden = dir / "golden" / "view.png";
  fs::create_directories(golden.parent_path());
  const Image8 expected = gradient(32, 32, 3);
  write_png(golden, expected);
  const fs::path out = dir / "out";

  // Within tolerance: no message and no files.
  Image8 close = expected;
  add_to(close, 3, 3, 0, 4);
  EXPECT_EQ(check_against_golden(close, golden, out, "view"), "");
  EXPECT_FALSE(fs::exists(out / "view.actual.png"));

  Image8 actual = expected;
  for (int x = 0; x < 10; ++x) add_to(actual, x, 7, 1, 100);
  const std::string message = check_against_golden(actual, golden, out, "view");
  ASSERT_FALSE(message.empty());
  EXPECT_NE(message.find("10 pixels"), std::string::npos) << message;
  EXPECT_EQ(read_png8(out / "view.actual.png").pixels, actual.pixels);
  EXPECT_EQ(read_png8(out / "view.expected.png").pixels, expected.pixels);
  const Image8 diff = read_png8(out / "view.diff.png");
  EXPECT_EQ(diff.pixels, compare_images(actual, expected).diff.pixels);
  // A looser fraction accepts the same image and clears the previous failure's files.
  EXPECT_EQ(check_against_golden(actual, golden, out, "view", 8, 0.02), "");
  EXPECT_FALSE(fs::exists(out / "view.diff.png"));

  const Image8 wrong_size = gradient(31, 32, 3);
  EXPECT_NE(check_against_golden(wrong_size, golden, out, "view").find("differs"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(out / "view.diff.png"));
}

TEST(ImageCompare, MissingGoldenIsAFailureUnlessUpdating) {
  NoGoldenUpdate guard;
  const fs::path dir = test::fresh_output_dir("image_compare", "missing");
  const fs::path golden = dir / "golden" / "new_view.png";
  const Image8 actual = gradient(8, 8, 4);
  const std::string message = check_against_golden(actual, golden, dir / "out", "new_view");
  EXPECT_NE(message.find("missing"), std::string::npos) << message;
  EXPECT_TRUE(fs::exists(dir / "out" / "new_view.actual.png"));
  EXPECT_FALSE(fs::exists(golden));

  ::setenv("SS_UPDATE_GOLDENS", "1", 1);
  EXPECT_EQ(check_against_golden(actual, golden, dir / "out", "new_view"), "");
  ::unsetenv("SS_UPDATE_GOLDENS");
  EXPECT_EQ(read_png8(golden).pixels, actual.pixels);
  EXPECT_EQ(check_against_golden(actual, golden, dir / "out", "new_view"), "");
}

}  // namespace ss
