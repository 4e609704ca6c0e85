// Tests of the orientation error between direction images and orientation bins, and of the
// direction image of strands through a camera.
#include "core/orientation/orientation_error.hpp"
#include "core/orientation/orientation_map.hpp"
#include "core/synthetic/capture_render.hpp"
#include "core/synthetic/hairstyle.hpp"
#include "core/synthetic/head_mesh.hpp"
#include "core/synthetic/synth_capture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace ss {
namespace {

constexpr double kDeg = M_PI / 180;
const float kNaN = std::numeric_limits<float>::quiet_NaN();

TEST(OrientationError, Distance) {
  EXPECT_DOUBLE_EQ(orientation_distance(0.3, 0.3), 0);
  EXPECT_NEAR(orientation_distance(0, 90 * kDeg), M_PI / 2, 1e-12);
  EXPECT_NEAR(orientation_distance(179 * kDeg, 1 * kDeg), 2 * kDeg, 1e-12);
  EXPECT_NEAR(orientation_distance(1 * kDeg, 179 * kDeg), 2 * kDeg, 1e-12);
  EXPECT_NEAR(orientation_distance(-1 * kDeg, 1 * kDeg), 2 * kDeg, 1e-12);
  EXPECT_NEAR(orientation_distance(181 * kDeg, 1 * kDeg), 0, 1e-12);
  EXPECT_NEAR(orientation_distance(10 * kDeg, 370 * kDeg), 0, 1e-12);
  EXPECT_NEAR(orientation_distance(0, 135 * kDeg), 45 * kDeg, 1e-12);
  EXPECT_TRUE(std::isnan(orientation_distance(kNaN, 0)));
  EXPECT_TRUE(std::isnan(orientation_distance(0, INFINITY)));
}

TEST(OrientationError, IdenticalAnglesHaveNoError) {
  const int w = 18, h = 10;
  std::vector<float> direction(w * h);
  std::vector<std::uint8_t> bins(w * h);
  for (int i = 0; i < w * h; ++i) {
    bins[i] = static_cast<std::uint8_t>(i % 180);
    direction[i] = static_cast<float>(bins[i] * kDeg);
  }
  const OrientationError e = orientation_error(direction, bins, w, h);
  EXPECT_EQ(e.width, w);
  EXPECT_EQ(e.height, h);
  ASSERT_EQ(e.error.size(), static_cast<std::size_t>(w * h));
  EXPECT_EQ(e.count, static_cast<std::size_t>(w * h));
  for (float v : e.error) EXPECT_LT(v, 1e-6f);
  EXPECT_LT(e.mean, 1e-6);
}

TEST(OrientationError, RightAnglesAndPeriodicity) {
  // Pixel 0: 90 degrees apart; pixel 1: 179 vs 1 degrees; pixel 2: 0 vs 179; pixel 3: 45 vs 135.
  const std::vector<float> direction = {0.0f, static_cast<float>(179 * kDeg), 0.0f,
                                        static_cast<float>(45 * kDeg)};
  const std::vector<std::uint8_t> bins = {90, 1, 179, 135};
  const OrientationError e = orientation_error(direction, bins, 2, 2);
  EXPECT_NEAR(e.error[0], M_PI / 2, 1e-6);
  EXPECT_NEAR(e.error[1], 2 * kDeg, 1e-6);
  EXPECT_NEAR(e.error[2], 1 * kDeg, 1e-6);
  EXPECT_NEAR(e.error[3], M_PI / 2, 1e-6);
  EXPECT_EQ(e.count, 4u);
  EXPECT_NEAR(e.mean, (M_PI / 2 + 2 * kDeg + 1 * kDeg + M_PI / 2) / 4, 1e-6);
}

TEST(OrientationError, MaskAndMissingDirectionsExcludePixels) {
  const std::vector<float> direction = {0.0f, 0.0f, kNaN, 0.0f, 0.0f, INFINITY};
  const std::vector<std::uint8_t> bins = {90, 10, 90, 90, 20, 0};
  const std::vector<std::uint8_t> mask = {255, 128, 255, 127, 0, 255};
  const OrientationError e = orientation_error(direction, bins, 3, 2, mask);
  EXPECT_NEAR(e.error[0], M_PI / 2, 1e-6);
  EXPECT_NEAR(e.error[1], 10 * kDeg, 1e-6);
  for (int i : {2, 3, 4, 5}) EXPECT_TRUE(std::isnan(e.error[i])) << i;
  EXPECT_EQ(e.count, 2u);
  EXPECT_NEAR(e.mean, (90 + 10) * kDeg / 2, 1e-6);
  // Without the mask the masked pixels count again.
  const OrientationError all = orientation_error(direction, bins, 3, 2);
  EXPECT_EQ(all.count, 4u);
  EXPECT_NEAR(all.mean, (90 + 10 + 90 + 20) * kDeg / 4, 1e-6);
  // Nothing defined: the mean is NaN.
  const std::vector<std::uint8_t> none(6, 0);
  const OrientationError empty = orientation_error(direction, bins, 3, 2, none);
  EXPECT_EQ(empty.count, 0u);
  EXPECT_TRUE(std::isnan(empty.mean));
}

TEST(OrientationError, RejectsBadInput) {
  const std::vector<float> direction(6, 0.0f);
  const std::vector<std::uint8_t> bins(6, 0), short_bins(5, 0), mask(7, 255);
  EXPECT_THROW(orientation_error(direction, short_bins, 3, 2), std::invalid_argument);
  EXPECT_THROW(orientation_error(direction, bins, 2, 2), std::invalid_argument);
  EXPECT_THROW(orientation_error(direction, bins, 3, 2, mask), std::invalid_argument);
  EXPECT_THROW(orientation_error(direction, bins, 0, 6), std::invalid_argument);
  std::vector<std::uint8_t> high = bins;
  high[4] = 180;
  try {
    orientation_error(direction, high, 3, 2);
    FAIL() << "bin 180 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("(1, 1)"), std::string::npos) << e.what();
  }
}

TEST(OrientationError, DirectionImageOfStrandsThroughACamera) {
  const MeshData head = synthetic::make_head_bust();
  synthetic::HairParams p = synthetic::hair_params(synthetic::HairPreset::Straight);
  p.strands = 600;
  const StrandSetData hair = synthetic::grow_hairstyle(head, p);
  const CameraRigData rig =
      synthetic::make_capture_cameras(3, 120, 100, {0, -0.05, 0}, 0.3, 38 * kDeg);
  std::size_t hidden = 0;
  for (const Camera& cam : rig.cameras) {
    SCOPED_TRACE(cam.name);
    const std::vector<float> occluded = strand_direction_image(cam, hair, &head);
    const std::vector<float> bare = strand_direction_image(cam, hair);
    ASSERT_EQ(occluded.size(), 120u * 100u);
    // The renderer's own direction pass.
    const synthetic::CaptureImage pass = synthetic::render_strand_directions(cam, &head, hair);
    ASSERT_EQ(std::memcmp(pass.direction.data(), occluded.data(), sizeof(float) * occluded.size()),
              0);
    // The head hides strands: fewer directions with it than without.
    std::size_t with = 0, without = 0;
    for (std::size_t i = 0; i < bare.size(); ++i) {
      with += std::isfinite(occluded[i]);
      without += std::isfinite(bare[i]);
      if (std::isfinite(occluded[i])) {
        EXPECT_TRUE(std::isfinite(bare[i]));
      }
    }
    EXPECT_GT(with, 300u);
    EXPECT_GE(without, with);
    hidden += without - with;
    // An orientation map that is the direction image rounded to whole degrees is within half a
    // degree of it everywhere.
    std::vector<std::uint8_t> bins(occluded.size(), 0);
    for (std::size_t i = 0; i < bins.size(); ++i)
      if (std::isfinite(occluded[i]))
        bins[i] = static_cast<std::uint8_t>(std::lround(occluded[i] / kDeg) % 180);
    const OrientationError e = orientation_error(occluded, bins, cam.width, cam.height);
    EXPECT_EQ(e.count, with);
    EXPECT_LT(e.mean, 0.4 * kDeg);
    for (float v : e.error) {
      if (std::isfinite(v)) {
        EXPECT_LE(v, 0.5 * kDeg + 1e-6);
      }
    }
    // A map turned by 30 degrees is off by 30 degrees.
    for (auto& b : bins) b = static_cast<std::uint8_t>((b + 30) % 180);
    const OrientationError turned = orientation_error(occluded, bins, cam.width, cam.height);
    EXPECT_NEAR(turned.mean, 30 * kDeg, 0.5 * kDeg);
  }
  EXPECT_GT(hidden, 100u);
}

// The whole capture chain agrees with itself: orientation maps computed from the rendered
// photographs match the projected directions of the ground-truth strands inside the hair mask.
TEST(OrientationError, MapsOfTheSyntheticCaptureFollowTheTruth) {
  const synthetic::HeadParams head_params{};
  const MeshData head = synthetic::make_head_bust(head_params);
  const StrandSetData hair =
      synthetic::grow_hairstyle(head, synthetic::hair_params(synthetic::HairPreset::Straight));
  const CameraRigData rig = synthetic::make_capture_cameras(
      3, 512, 512, Eigen::Vector3d(0, -0.05, -0.02), 0.3, 38 * std::numbers::pi / 180);
  std::vector<double> medians;
  for (const Camera& camera : rig.cameras) {
    // Seen from above, strands run towards the camera and their projected direction is not
    // defined well enough to compare: judge the views from the side.
    const Eigen::Vector3d forward = camera.rotation.conjugate() * Eigen::Vector3d::UnitZ();
    if (forward.y() < -0.7) continue;
    const synthetic::CaptureImage shot = synthetic::render_capture(camera, &head, hair);
    RgbImage photo{shot.width, shot.height, std::vector<float>(shot.rgb.begin(), shot.rgb.end())};
    MaskImage mask{shot.width, shot.height, shot.hair_mask};
    OrientationOptions options;
    options.mask = &mask;
    const OrientationMap map = compute_orientation_map(photo, options);
    const OrientationError e =
        orientation_error(shot.direction, map.bins, shot.width, shot.height, shot.hair_mask);
    ASSERT_GT(e.count, 5000u);
    std::vector<float> defined;
    for (float v : e.error)
      if (std::isfinite(v)) defined.push_back(v);
    std::nth_element(defined.begin(), defined.begin() + defined.size() / 2, defined.end());
    medians.push_back(defined[defined.size() / 2] / kDeg);
    EXPECT_LT(e.mean / kDeg, 16.0) << camera.name;
  }
  ASSERT_GE(medians.size(), 2u);
  for (double m : medians) EXPECT_LT(m, 8.0);
}

}  // namespace
}  // namespace ss
