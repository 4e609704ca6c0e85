#include "core/capture/undistort.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ss {
namespace {

Camera opencv_camera() {
  Camera c;
  c.name = "lens";
  c.model = CameraModel::OpenCV;
  c.width = 160;
  c.height = 120;
  c.fx = 150;
  c.fy = 145;
  c.cx = 81.5;
  c.cy = 58.25;
  c.distortion = {-0.21, 0.05, 0.002, -0.001};
  return c;
}

// An image whose value at pixel (i, j) is i (or j), so a resampled pixel tells exactly where it
// read from (the image is narrower than 256 pixels).
Image8 ramp(const Camera& c, bool along_x) {
  Image8 image{c.width, c.height, 1, {}};
  image.pixels.resize(image.expected_size());
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x)
      image.pixels[static_cast<std::size_t>(y) * c.width + x] =
          static_cast<std::uint8_t>(along_x ? x : y);
  return image;
}

TEST(Undistort, CameraBecomesPinholeWithSameIntrinsics) {
  const Camera c = opencv_camera();
  const Camera u = undistorted_camera(c);
  EXPECT_EQ(u.model, CameraModel::Pinhole);
  EXPECT_TRUE(u.distortion.empty());
  EXPECT_EQ(u.fx, c.fx);
  EXPECT_EQ(u.cy, c.cy);
  Camera radial = c;
  radial.model = CameraModel::Radial;
  radial.fy = radial.fx;
  radial.distortion = {0.1, 0.0};
  EXPECT_EQ(undistorted_camera(radial).model, CameraModel::SimplePinhole);
  EXPECT_TRUE(has_distortion(radial));
  radial.distortion = {0.0, 0.0};
  EXPECT_FALSE(has_distortion(radial));
}

TEST(Undistort, DistortionMatchesColmapFormula) {
  Camera c = opencv_camera();
  const Eigen::Vector2d n(0.3, -0.2);
  const double r2 = 0.13, radial = -0.21 * r2 + 0.05 * r2 * r2;
  const Eigen::Vector2d d = distort_normalized(c, n);
  EXPECT_NEAR(d.x(), 0.3 + 0.3 * radial + 2 * 0.002 * 0.3 * -0.2 + -0.001 * (r2 + 2 * 0.09), 1e-15);
  EXPECT_NEAR(d.y(), -0.2 - 0.2 * radial + 2 * -0.001 * 0.3 * -0.2 + 0.002 * (r2 + 2 * 0.04),
              1e-15);
  c.model = CameraModel::SimpleRadial;
  c.distortion = {0.1};
  EXPECT_NEAR(distort_normalized(c, n).x(), 0.3 * (1 + 0.1 * r2), 1e-15);
}

// Every undistorted pixel must read the source where the COLMAP model says its ray lands,
// including the half-pixel offset between COLMAP's and OpenCV's pixel centres.
TEST(Undistort, EachPixelReadsItsDistortedPosition) {
  const Camera c = opencv_camera();
  for (bool along_x : {true, false}) {
    const Image8 source = ramp(c, along_x);
    const Image8 out = undistort_image(c, source);
    int checked = 0;
    for (int y = 10; y < c.height - 10; y += 7)
      for (int x = 10; x < c.width - 10; x += 7) {
        const Eigen::Vector2d n((x + 0.5 - c.cx) / c.fx, (y + 0.5 - c.cy) / c.fy);
        const Eigen::Vector2d d = distort_normalized(c, n);
        const double sx = d.x() * c.fx + c.cx - 0.5, sy = d.y() * c.fy + c.cy - 0.5;
        if (sx < 0 || sy < 0 || sx > c.width - 1 || sy > c.height - 1) continue;
        const double expected = along_x ? sx : sy;
        const double got = out.pixels[static_cast<std::size_t>(y) * c.width + x];
        // remap interpolates with 5-bit weights and rounds to 8 bits.
        EXPECT_NEAR(got, expected, 0.55) << "pixel " << x << "," << y;
        ++checked;
      }
    EXPECT_GT(checked, 200);
  }
}

TEST(Undistort, NearestKeepsMaskValuesAndNoDistortionIsIdentity) {
  Camera c = opencv_camera();
  Image8 mask{c.width, c.height, 1, std::vector<std::uint8_t>(160 * 120, 0)};
  for (int y = 30; y < 90; ++y)
    for (int x = 40; x < 120; ++x) mask.pixels[static_cast<std::size_t>(y) * 160 + x] = 255;
  const Image8 out = undistort_image(c, mask, ResampleFilter::Nearest);
  for (std::uint8_t v : out.pixels) EXPECT_TRUE(v == 0 || v == 255);
  c.distortion = {0, 0, 0, 0};
  EXPECT_EQ(undistort_image(c, mask).pixels, mask.pixels);
}

TEST(Undistort, FloatPlanesFollowTheSameMap) {
  const Camera c = opencv_camera();
  std::vector<float> plane(static_cast<std::size_t>(c.width) * c.height);
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) plane[static_cast<std::size_t>(y) * c.width + x] = 0.5f * x;
  const std::vector<float> out = undistort_plane(c, plane);
  for (int y = 10; y < c.height - 10; y += 9)
    for (int x = 10; x < c.width - 10; x += 9) {
      const Eigen::Vector2d n((x + 0.5 - c.cx) / c.fx, (y + 0.5 - c.cy) / c.fy);
      const double sx = distort_normalized(c, n).x() * c.fx + c.cx - 0.5;
      // remap quantises source positions to 1/32 pixel.
      EXPECT_NEAR(out[static_cast<std::size_t>(y) * c.width + x], 0.5 * sx, 0.5 / 32 + 1e-4);
    }
  EXPECT_THROW(undistort_plane(c, std::vector<float>(10)), std::invalid_argument);
}

TEST(Undistort, WrongSizeIsRejected) {
  const Camera c = opencv_camera();
  Image8 small{10, 10, 3, std::vector<std::uint8_t>(300, 0)};
  EXPECT_THROW(undistort_image(c, small), std::invalid_argument);
}

}  // namespace
}  // namespace ss
