// The orientation job as the orient command and the Capture workspace run it.
#include <gtest/gtest.h>

#include "core/io/png_image.hpp"
#include "core/orientation/orientation_job.hpp"
#include "support/test_paths.hpp"

namespace ss {
namespace {

namespace fs = std::filesystem;

Image8 stripes(int w, int h) {
  Image8 im{w, h, 3, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        im.pixels[(static_cast<std::size_t>(y) * w + x) * 3 + c] = (x / 3) % 2 ? 220 : 30;
  return im;
}

TEST(OrientationJob, EachPhotoGetsAMapOrAnErrorAndTheBatchGoesOn) {
  const fs::path dir = test::fresh_output_dir("orientation_job", "batch");
  write_png(dir / "a.png", stripes(24, 20));
  write_png(dir / "mask.png", Image8{10, 10, 1, std::vector<std::uint8_t>(100, 255)});
  std::vector<OrientationPhoto> photos(3);
  photos[0].image = dir / "a.png";
  photos[1].image = dir / "missing.png";
  photos[2].image = dir / "a.png";
  photos[2].mask_file = dir / "mask.png";
  JobProgress progress;
  std::vector<std::size_t> done;
  OrientationJobEvents events;
  events.on_photo = [&](std::size_t i, const OrientationPhotoResult&) { done.push_back(i); };
  const auto results = run_orientation_job(photos, {}, &progress, events);
  ASSERT_EQ(results.size(), 3u);
  EXPECT_TRUE(results[0].error.empty()) << results[0].error;
  EXPECT_EQ(results[0].map.width, 24);
  EXPECT_FALSE(results[0].masked);
  EXPECT_NE(results[1].error.find("missing.png"), std::string::npos) << results[1].error;
  EXPECT_NE(results[2].error.find("10x10"), std::string::npos) << results[2].error;
  EXPECT_EQ(done, (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_DOUBLE_EQ(progress.fraction(), 1.0);
}

TEST(OrientationJob, RigPhotosCarryTheirCameraAndLayerMasks) {
  const fs::path dir = test::fresh_output_dir("orientation_job", "rig");
  write_png(dir / "c0.png", stripes(16, 12));
  CameraRigData rig;
  rig.cameras.resize(3);
  for (Camera& c : rig.cameras) c.width = 16, c.height = 12, c.fx = c.fy = 20, c.cx = 8, c.cy = 6;
  rig.cameras[0].image_path = (dir / "c0.png").string();
  rig.cameras[2].image_path = (dir / "c0.png").string();
  rig.cameras[2].width = 17;  // the photo is of another size
  auto mask = std::make_shared<ImageLayerData>();
  mask->width = 16, mask->height = 12, mask->channels = 1;
  mask->pixels.assign(16 * 12, 1.f);
  std::vector<int> camera_of;
  const auto photos = rig_orientation_photos(rig, {mask, nullptr, nullptr}, &camera_of);
  ASSERT_EQ(photos.size(), 2u);
  EXPECT_EQ(camera_of, (std::vector<int>{0, 2}));
  ASSERT_TRUE(photos[0].mask);
  EXPECT_EQ(photos[0].mask->pixels.front(), 255);
  const auto results = run_orientation_job(photos, {});
  EXPECT_TRUE(results[0].masked);
  EXPECT_TRUE(results[0].error.empty()) << results[0].error;
  EXPECT_NE(results[1].error.find("camera"), std::string::npos) << results[1].error;
  const auto [bins, variance] = orientation_layers(results[0].map, 0, "c0.png");
  EXPECT_EQ(bins.semantic, ImageSemantic::Orientation);
  EXPECT_EQ(variance.semantic, ImageSemantic::Variance);
  EXPECT_EQ(bins.pixels.size(), 16u * 12u);
}

TEST(OrientationJob, CancelThrows) {
  const fs::path dir = test::fresh_output_dir("orientation_job", "cancel");
  write_png(dir / "a.png", stripes(16, 16));
  std::vector<OrientationPhoto> photos(1);
  photos[0].image = dir / "a.png";
  JobProgress progress;
  progress.request_cancel();
  EXPECT_THROW(run_orientation_job(photos, {}, &progress), JobCancelled);
}

}  // namespace
}  // namespace ss
