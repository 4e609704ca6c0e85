#include "core/io/file_error.hpp"
#include "core/io/image_file.hpp"
#include "core/io/orientation_map_file.hpp"
#include "core/io/png_image.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace fs = std::filesystem;

namespace ss {
namespace {

fs::path out_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = test::output_dir("orientation_map_file") / (info ? info->name() : "shared");
  fs::create_directories(dir);
  return dir;
}

OrientationMap random_map(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  OrientationMap m;
  m.width = w;
  m.height = h;
  for (int i = 0; i < w * h; ++i) {
    m.bins.push_back(static_cast<std::uint8_t>(rng() % 180));
    m.variance.push_back(std::uniform_real_distribution<float>(0.001f, 2.0f)(rng));
  }
  m.variance[0] = kMaskedVariance;
  m.bins[0] = 0;
  return m;
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

TEST(OrientationMapFile, RoundTrip) {
  const fs::path dir = out_dir();
  const OrientationMap m = random_map(33, 21, 1);
  write_orientation_png(dir / "o.png", m);
  write_variance_tiff(dir / "v.tiff", m);
  const OrientationMap back = read_orientation_map(dir / "o.png", dir / "v.tiff");
  EXPECT_EQ(back.width, 33);
  EXPECT_EQ(back.height, 21);
  EXPECT_EQ(back.bins, m.bins);
  EXPECT_EQ(back.variance, m.variance);
  // The PNG is plain 8-bit grey holding degrees, as Neural Haircut's loader reads it.
  const Image8 png = read_png8(dir / "o.png");
  EXPECT_EQ(png.channels, 1);
  EXPECT_EQ(png.pixels, m.bins);
  EXPECT_TRUE(read_orientation_png(dir / "o.png").variance.empty());
}

TEST(OrientationMapFile, PreviewHueAndBrightness) {
  OrientationMap m;
  m.width = 5;
  m.height = 1;
  m.bins = {0, 60, 120, 30, 0};
  m.variance = {0.01f, 0.01f, 0.01f, 0.5f, kMaskedVariance};
  const Image8 p = orientation_preview(m);
  ASSERT_EQ(p.channels, 3);
  ASSERT_EQ(p.pixels.size(), 15u);
  auto px = [&](int i) {
    return std::array<int, 3>{p.pixels[3 * i], p.pixels[3 * i + 1], p.pixels[3 * i + 2]};
  };
  EXPECT_EQ(px(0), (std::array<int, 3>{255, 0, 0}));  // 0 degrees: red
  EXPECT_EQ(px(1), (std::array<int, 3>{0, 255, 0}));  // 60: green
  EXPECT_EQ(px(2), (std::array<int, 3>{0, 0, 255}));  // 120: blue
  EXPECT_EQ(px(4), (std::array<int, 3>{0, 0, 0}));    // masked: black
  // Pixel 3 has the least confidence: darkest of the unmasked, hue 30 (orange-yellow).
  EXPECT_EQ(px(3), (std::array<int, 3>{0, 0, 0}));
  const fs::path dir = out_dir();
  write_orientation_preview(dir / "p.png", m);
  const Image8 back = read_png8(dir / "p.png");
  EXPECT_EQ(back.pixels, p.pixels);

  // Brightness grows with confidence, robustly: one outlier does not darken the rest.
  OrientationMap g;
  g.width = 100;
  g.height = 1;
  for (int i = 0; i < 100; ++i) {
    g.bins.push_back(0);
    g.variance.push_back(0.05f + 0.01f * i);
  }
  g.variance[99] = 1e-12f;
  const Image8 q = orientation_preview(g);
  for (int i = 1; i < 98; ++i) EXPECT_GE(q.pixels[3 * (i - 1)], q.pixels[3 * i]);
  EXPECT_GT(q.pixels[3 * 3], 200);
  EXPECT_EQ(q.pixels[3 * 99], 255);
}

TEST(OrientationMapFile, BadMapsAreNotWritten) {
  const fs::path dir = out_dir();
  OrientationMap m = random_map(4, 4, 2);
  m.bins[5] = 180;
  EXPECT_NE(error_of([&] { write_orientation_png(dir / "bad.png", m); }).find("(1, 1)"),
            std::string::npos);
  m.bins.pop_back();
  EXPECT_THROW(write_orientation_png(dir / "bad.png", m), FileError);
  m.variance.pop_back();
  EXPECT_THROW(write_variance_tiff(dir / "bad.tiff", m), FileError);
  EXPECT_THROW(orientation_preview(m), std::invalid_argument);
  EXPECT_THROW(write_orientation_png(dir / "bad.png", OrientationMap{}), FileError);
  EXPECT_FALSE(fs::exists(dir / "bad.png"));
  EXPECT_FALSE(fs::exists(dir / "bad.tiff"));
}

TEST(OrientationMapFile, BadFilesNameTheFileAndTheProblem) {
  const fs::path dir = out_dir();
  write_png(dir / "rescaled.png", Image8{3, 1, 1, {0, 90, 255}});
  const std::string e1 = error_of([&] { read_orientation_png(dir / "rescaled.png"); });
  EXPECT_NE(e1.find("rescaled.png"), std::string::npos) << e1;
  EXPECT_NE(e1.find("255 at pixel (2, 0)"), std::string::npos) << e1;
  write_png(dir / "rgb.png", Image8{1, 1, 3, {1, 2, 3}});
  EXPECT_NE(error_of([&] { read_orientation_png(dir / "rgb.png"); }).find("3 channels"),
            std::string::npos);

  const OrientationMap m = random_map(6, 4, 3);
  write_orientation_png(dir / "o.png", m);
  write_variance_tiff(dir / "v.tiff", random_map(4, 6, 4));
  const std::string e2 = error_of([&] { read_orientation_map(dir / "o.png", dir / "v.tiff"); });
  EXPECT_NE(e2.find("v.tiff"), std::string::npos) << e2;
  EXPECT_NE(e2.find("4x6"), std::string::npos) << e2;
  EXPECT_NE(e2.find("6x4"), std::string::npos) << e2;
  FloatImage neg{6, 4, std::vector<float>(24, 0.5f)};
  neg.pixels[13] = -1.0f;
  write_float_tiff(dir / "neg.tiff", neg);
  EXPECT_NE(error_of([&] { read_orientation_map(dir / "o.png", dir / "neg.tiff"); }).find("(1, 2)"),
            std::string::npos);
  neg.pixels[13] = std::numeric_limits<float>::quiet_NaN();
  write_float_tiff(dir / "nan.tiff", neg);
  EXPECT_THROW(read_orientation_map(dir / "o.png", dir / "nan.tiff"), FileError);
  EXPECT_NE(
      error_of([&] { read_orientation_map(dir / "o.png", dir / "none.tiff"); }).find("none.tiff"),
      std::string::npos);
  EXPECT_NE(
      error_of([&] { read_orientation_map(dir / "none.png", dir / "v.tiff"); }).find("none.png"),
      std::string::npos);
}

}  // namespace
}  // namespace ss
