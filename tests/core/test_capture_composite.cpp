#include "core/capture/capture_composite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace ss {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

ImageLayerData layer(int w, int h, float value) {
  ImageLayerData d;
  d.width = w;
  d.height = h;
  d.channels = 1;
  d.pixels.assign(static_cast<std::size_t>(w) * h, value);
  return d;
}

Eigen::Vector3f pixel(const Image8& image, int x, int y) {
  const std::uint8_t* p = &image.pixels[(static_cast<std::size_t>(y) * image.width + x) * 3];
  return Eigen::Vector3f(p[0], p[1], p[2]);
}

TEST(CaptureComposite, HueFollowsTheOrientationConvention) {
  EXPECT_TRUE(orientation_hue(0.f).isApprox(Eigen::Vector3f(1, 0, 0)));
  EXPECT_TRUE(orientation_hue(kPi / 3).isApprox(Eigen::Vector3f(0, 1, 0), 1e-5f));
  EXPECT_TRUE(orientation_hue(2 * kPi / 3).isApprox(Eigen::Vector3f(0, 0, 1), 1e-5f));
  // π-periodic: a strand and its reverse have one colour.
  EXPECT_LT((orientation_hue(0.3f) - orientation_hue(0.3f + kPi)).norm(), 1e-5f);
  EXPECT_LT((orientation_hue(0.3f) - orientation_hue(0.3f - kPi)).norm(), 1e-5f);
  EXPECT_LT(heat_color(0.f).norm(), 0.05f);
  EXPECT_GT(heat_color(1.f).minCoeff(), 0.6f);
}

TEST(CaptureComposite, LayersBlendOnlyWhereTheyApply) {
  const int w = 6, h = 4;
  Image8 photo{w, h, 3, std::vector<std::uint8_t>(w * h * 3, 100)};
  ImageLayerData mask = layer(w, h, 0.f);
  for (int x = 0; x < 3; ++x) mask.pixels[static_cast<std::size_t>(w) + x] = 1.f;  // row 1, x 0..2
  const ImageLayerData orientation = layer(w, h, kPi / 3);
  CaptureViewPlanes planes;
  planes.width = w;
  planes.height = h;
  planes.photo = &photo;
  planes.hair_mask = &mask;
  planes.orientation = &orientation;
  CaptureLayerToggles toggles;
  EXPECT_EQ(compose_capture_view(planes, toggles).pixels, photo.pixels);  // photo alone
  toggles.orientation = true;
  toggles.opacity = 1.f;
  const Image8 out = compose_capture_view(planes, toggles);
  EXPECT_EQ(pixel(out, 1, 1), Eigen::Vector3f(0, 255, 0));      // inside the mask: the hue
  EXPECT_EQ(pixel(out, 4, 1), Eigen::Vector3f(100, 100, 100));  // outside: the photo
  toggles.photo = false;
  EXPECT_EQ(pixel(compose_capture_view(planes, toggles), 4, 1),
            pixel(compose_capture_view(planes, toggles), 5, 3));
  EXPECT_LT(pixel(compose_capture_view(planes, toggles), 4, 1).maxCoeff(), 60.f);
}

TEST(CaptureComposite, StrandsErrorAndSilhouette) {
  const int w = 5, h = 5;
  std::vector<float> strands(w * h, std::nanf(""));
  strands[12] = 2 * kPi / 3;
  std::vector<float> error(w * h, std::nanf(""));
  error[0] = 0.f;
  error[4] = kPi / 2;
  std::vector<std::uint8_t> coverage(w * h, 0);
  for (int y = 1; y < 4; ++y)
    for (int x = 1; x < 4; ++x) coverage[static_cast<std::size_t>(y) * w + x] = 255;
  CaptureViewPlanes planes;
  planes.width = w;
  planes.height = h;
  planes.strand_angle = &strands;
  planes.orientation_error = &error;
  planes.mesh_coverage = &coverage;
  CaptureLayerToggles toggles;
  toggles.strands = toggles.error = toggles.silhouette = true;
  toggles.opacity = 1.f;
  const Image8 out = compose_capture_view(planes, toggles);
  EXPECT_EQ(pixel(out, 0, 0), Eigen::Vector3f(0, 255, 26));    // no error: green
  EXPECT_EQ(pixel(out, 4, 0), Eigen::Vector3f(255, 0, 26));    // 90°: red
  EXPECT_EQ(pixel(out, 1, 1), Eigen::Vector3f(255, 217, 51));  // outline of the mesh
  EXPECT_NE(pixel(out, 2, 2), Eigen::Vector3f(255, 217, 51));  // inside: strand, not outline
  EXPECT_EQ(pixel(out, 2, 2), Eigen::Vector3f(0, 0, 255));
}

TEST(CaptureComposite, ReadoutAndSizeChecks) {
  const int w = 4, h = 3;
  ImageLayerData orientation = layer(w, h, 0.f);
  orientation.pixels[5] = 37.f * kPi / 180.f;
  const ImageLayerData variance = layer(w, h, 0.5f);
  CaptureViewPlanes planes;
  planes.width = w;
  planes.height = h;
  planes.orientation = &orientation;
  planes.variance = &variance;
  const auto r = read_capture_pixel(planes, 1, 1);
  ASSERT_TRUE(r);
  EXPECT_EQ(*r->bin_degrees, 37);
  EXPECT_FLOAT_EQ(*r->variance, 0.5f);
  EXPECT_FLOAT_EQ(*r->confidence, 4.f);
  EXPECT_FALSE(r->mask);
  EXPECT_FALSE(r->rgb);
  EXPECT_FALSE(read_capture_pixel(planes, 4, 0));
  EXPECT_FALSE(read_capture_pixel(planes, -1, 0));
  const ImageLayerData wrong = layer(3, 3, 0.f);
  planes.variance = &wrong;
  EXPECT_THROW(compose_capture_view(planes, {}), std::invalid_argument);
}

}  // namespace
}  // namespace ss
