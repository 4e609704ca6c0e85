// The Capture workspace end to end without a window: open a capture folder, compute orientation
// maps as a job, compose the camera picture, read pixels back; bad files are reported per view.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "app/studio.hpp"
#include "app/workspaces/capture_workspace.hpp"
#include "core/capture/capture_scene.hpp"
#include "core/io/colmap_model.hpp"
#include "core/io/png_image.hpp"
#include "render/offscreen/offscreen_context.hpp"
#include "support/test_paths.hpp"

namespace fs = std::filesystem;

namespace ss {
namespace {

constexpr int kW = 96, kH = 80;

// Stripes whose direction is (sin a, cos a) in pixel coordinates: bin a in the map convention.
Image8 stripes(float angle_deg) {
  const float a = angle_deg * std::numbers::pi_v<float> / 180.f;
  // Intensity varies across the stripes, along the normal (cos a, -sin a).
  Image8 image{kW, kH, 3, std::vector<std::uint8_t>(kW * kH * 3)};
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const float u = std::cos(a) * x - std::sin(a) * y;
      const auto v = static_cast<std::uint8_t>(
          128 + 100 * std::sin(2 * std::numbers::pi_v<float> * 0.23f * u));
      for (int c = 0; c < 3; ++c) image.pixels[(static_cast<std::size_t>(y) * kW + x) * 3 + c] = v;
    }
  return image;
}

fs::path make_capture() {
  const fs::path d = test::output_dir("capture_workspace") / "capture";
  fs::remove_all(d);
  CameraRigData rig;
  for (int i = 0; i < 3; ++i) {
    Camera c;
    c.name = "view_00" + std::to_string(i) + ".png";
    c.width = kW;
    c.height = kH;
    c.fx = c.fy = 80;
    c.cx = kW / 2.0;
    c.cy = kH / 2.0;
    c.translation = Eigen::Vector3d(0, 0, 1);
    rig.cameras.push_back(c);
  }
  write_colmap_text(rig, d / "sparse" / "0");
  fs::create_directories(d / "images");
  fs::create_directories(d / "masks" / "hair");
  write_png(d / "images" / "view_000.png", stripes(30));
  write_png(d / "images" / "view_001.png", stripes(120));
  Image8 wrong = stripes(0);
  wrong.width = kW / 2;
  wrong.pixels.resize(wrong.expected_size());
  write_png(d / "images" / "view_002.png", wrong);
  Image8 mask{kW, kH, 1, std::vector<std::uint8_t>(kW * kH, 0)};
  for (int y = 20; y < 60; ++y)
    for (int x = 24; x < 72; ++x) mask.pixels[static_cast<std::size_t>(y) * kW + x] = 255;
  write_png(d / "masks" / "hair" / "view_000.png", mask);
  return d;
}

class CaptureWorkspaceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    context_ = create_offscreen_context(64, 64);
    engine_ = create_gl_engine(std::filesystem::path(SS_SOURCE_DIR) / "resources" / "shaders");
  }
  void TearDown() override {
    engine_.reset();
    context_.reset();
  }
  void settle(Studio& studio) {
    for (int i = 0; i < 20 && !(studio.jobs().idle() && !studio.module<CaptureWorkspace>().busy());
         ++i) {
      studio.jobs().wait_all();
      studio.tick(0.0, false);
    }
    studio.tick(0.0, false);
  }
  std::unique_ptr<OffscreenContext> context_;
  std::unique_ptr<RenderEngine> engine_;
};

TEST_F(CaptureWorkspaceTest, MapsAreComputedAsAJobAndShownPerPixel) {
  Studio studio(*engine_, {});
  std::string error;
  ASSERT_TRUE(studio.open_capture_now(make_capture(), &error)) << error;
  EXPECT_EQ(studio.workspace(), Workspace::Capture);
  const NodeId rig = studio.scene().first_of_kind(NodeKind::CameraRig)->id;
  EXPECT_TRUE(find_camera_layers(studio.scene(), rig, 0).hair_mask);

  studio.module<CaptureWorkspace>().compute_orientation_maps();
  EXPECT_TRUE(studio.module<CaptureWorkspace>().state().computing_maps);
  settle(studio);
  EXPECT_FALSE(studio.module<CaptureWorkspace>().state().computing_maps);
  const CameraLayers l0 = find_camera_layers(studio.scene(), rig, 0);
  const CameraLayers l1 = find_camera_layers(studio.scene(), rig, 1);
  ASSERT_TRUE(l0.orientation && l0.variance && l1.orientation);
  EXPECT_FALSE(find_camera_layers(studio.scene(), rig, 2).orientation);  // wrong size
  bool reported = false;
  for (const Message& m : studio.messages())
    reported |= m.level == Message::Error && m.text.find("view_002.png") != std::string::npos;
  EXPECT_TRUE(reported);
  EXPECT_EQ(studio.undo().undo_label(), "Compute orientation maps");

  // Inside the mask the stripes' bin; outside the mask the masked value.
  const auto bin_at = [&](const ImageLayerData& d, int x, int y) {
    return std::lround(d.pixels[static_cast<std::size_t>(y) * kW + x] * 180.f /
                       std::numbers::pi_v<float>);
  };
  EXPECT_NEAR(bin_at(*l0.orientation, 48, 40), 30, 1);
  EXPECT_NEAR(bin_at(*l1.orientation, 48, 40), 120, 1);
  EXPECT_EQ(bin_at(*l0.orientation, 5, 5), 0);

  // The camera picture is composed off the UI thread and read per pixel.
  studio.set_workspace(Workspace::Capture);
  CaptureViewState& view = studio.module<CaptureWorkspace>().state();
  view.image_view = true;
  view.camera = 0;
  view.toggles.orientation = true;
  view.toggles.opacity = 1.f;
  studio.tick(0.0, false);
  EXPECT_TRUE(view.composing);
  settle(studio);
  ASSERT_TRUE(view.picture);
  EXPECT_EQ(view.picture->camera, 0);
  ASSERT_TRUE(view.picture->photo);
  const Image8& picture = view.picture->picture;
  ASSERT_EQ(picture.width, kW);
  const Eigen::Vector3f hue = orientation_hue(30.f * std::numbers::pi_v<float> / 180.f) * 255.f;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(picture.pixels[(40 * kW + 48) * 3 + c], hue[c], 1.0);
  // A second tick with nothing changed composes nothing.
  studio.tick(0.0, false);
  EXPECT_FALSE(view.composing);
}

TEST_F(CaptureWorkspaceTest, UnusableFoldersLeaveTheSceneAlone) {
  Studio studio(*engine_, {});
  studio.load_demo_now("straight");
  const std::size_t nodes = studio.scene().size();
  std::string error;
  EXPECT_FALSE(studio.open_capture_now(test::output_dir("capture_workspace") / "nowhere", &error));
  EXPECT_NE(error.find("nowhere"), std::string::npos);
  EXPECT_EQ(studio.scene().size(), nodes);
}

}  // namespace
}  // namespace ss
