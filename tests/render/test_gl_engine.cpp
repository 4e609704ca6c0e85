// The GL backend on the OSMesa context: caching by revision, level of detail, strand styles.
#include <gtest/gtest.h>

#include "render/engine.hpp"
#include "render/offscreen/offscreen_context.hpp"
#include "support/test_paths.hpp"

namespace ss {
namespace {

class GlEngineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    context_ = create_offscreen_context(64, 64);
    engine_ = create_gl_engine(std::filesystem::path(SS_SOURCE_DIR) / "resources" / "shaders");
  }
  void TearDown() override {
    engine_.reset();
    context_.reset();
  }

  static std::shared_ptr<StrandSetData> fan(std::size_t strands) {
    auto s = std::make_shared<StrandSetData>(StrandSetData::uniform(strands, 20));
    for (std::size_t k = 0; k < strands; ++k)
      for (int i = 0; i < 20; ++i)
        s->positions.row(s->offsets[k] + i) << -0.2f + 0.4f * k / strands, 0.2f - 0.02f * i, 0.f;
    return s;
  }
  static std::size_t non_background(const Image8& image) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < image.pixels.size(); i += 4)
      if (image.pixels[i] != image.pixels[0] || image.pixels[i + 1] != image.pixels[1] ||
          image.pixels[i + 2] != image.pixels[2])
        ++n;
    return n;
  }
  ViewCamera camera() const {
    OrbitCamera orbit;
    orbit.distance = 0.8f;
    return orbit.view(160, 120);
  }

  std::unique_ptr<OffscreenContext> context_;
  std::unique_ptr<RenderEngine> engine_;
};

TEST_F(GlEngineTest, UploadsOnlyWhatChanged) {
  Scene scene;
  ViewSettings settings;
  settings.show_grid = settings.show_axes = false;
  const NodeId hair = scene.add("hair", fan(50));
  engine_->render(scene, camera(), settings);
  EXPECT_EQ(engine_->stats().uploads, 1u);
  engine_->render(scene, camera(), settings);
  EXPECT_EQ(engine_->stats().uploads, 0u);
  scene.set_payload(hair, fan(60));
  engine_->render(scene, camera(), settings);
  EXPECT_EQ(engine_->stats().uploads, 1u);
  EXPECT_EQ(engine_->stats().segments_drawn, 60u * 19);
  // Renaming or selecting bumps the revision but keeps the payload: no upload.
  scene.set_name(hair, "renamed");
  scene.select_only(hair);
  engine_->render(scene, camera(), settings);
  EXPECT_EQ(engine_->stats().uploads, 0u);
}

TEST_F(GlEngineTest, LevelOfDetailDrawsAFraction) {
  Scene scene;
  ViewSettings settings;
  scene.add("hair", fan(1000));
  settings.strand_fraction = 0.1f;
  engine_->render(scene, camera(), settings);
  EXPECT_EQ(engine_->stats().segments_drawn, 100u * 19);
  settings.strand_fraction = 1.f;
  engine_->render(scene, camera(), settings);
  EXPECT_EQ(engine_->stats().segments_drawn, 1000u * 19);
}

TEST_F(GlEngineTest, HiddenNodesAreNotDrawnAndRibbonsCoverMore) {
  Scene scene;
  ViewSettings settings;
  settings.show_grid = settings.show_axes = false;
  const NodeId hair = scene.add("hair", fan(10));
  engine_->render(scene, camera(), settings);
  const std::size_t lines = non_background(engine_->read_pixels());
  EXPECT_GT(lines, 100u);
  settings.strand_style = StrandStyle::Ribbons;
  settings.ribbon_width = 0.03f;  // about 6 pixels here
  engine_->render(scene, camera(), settings);
  const std::size_t ribbons = non_background(engine_->read_pixels());
  EXPECT_GT(ribbons, 3 * lines);
  scene.set_visible(hair, false);
  engine_->render(scene, camera(), settings);
  EXPECT_EQ(non_background(engine_->read_pixels()), 0u);
}

TEST_F(GlEngineTest, ColourModesChangeThePicture) {
  Scene scene;
  ViewSettings settings;
  settings.show_grid = settings.show_axes = false;
  scene.add("hair", fan(40));
  settings.strand_color = StrandColorMode::Uniform;
  engine_->render(scene, camera(), settings);
  const Image8 uniform = engine_->read_pixels();
  settings.strand_color = StrandColorMode::RootToTip;
  engine_->render(scene, camera(), settings);
  const Image8 root_to_tip = engine_->read_pixels();
  EXPECT_NE(uniform.pixels, root_to_tip.pixels);
  // Vertical strands: in direction mode the hue is that of angle 0, red.
  settings.strand_color = StrandColorMode::Direction;
  engine_->render(scene, camera(), settings);
  const Image8 direction = engine_->read_pixels();
  std::size_t red = 0;
  for (std::size_t i = 0; i < direction.pixels.size(); i += 4)
    if (direction.pixels[i] > 200 && direction.pixels[i + 1] < 60 && direction.pixels[i + 2] < 60)
      ++red;
  EXPECT_GT(red, 100u);
}

TEST_F(GlEngineTest, CameraFrustumShowsItsImageThumbnail) {
  // A pure green photo on a camera looking at the origin from +z; the view looks at the camera's
  // image plane from behind the camera, so the thumbnail fills part of the picture.
  const auto image_path = test::output_dir("gl_engine") / "green.png";
  Image8 green;
  green.width = 64;
  green.height = 48;
  green.channels = 3;
  green.pixels.assign(64 * 48 * 3, 0);
  for (std::size_t i = 1; i < green.pixels.size(); i += 3) green.pixels[i] = 255;
  write_png(image_path, green);
  auto rig = std::make_shared<CameraRigData>();
  Camera cam;
  cam.width = 64;
  cam.height = 48;
  cam.fx = cam.fy = 60;
  cam.cx = 32;
  cam.cy = 24;
  cam.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitY()));
  cam.translation = {0, 0, 1};  // centre at (0, 0, 1), looking down -z
  cam.image_path = image_path.string();
  rig->cameras.push_back(cam);
  Scene scene;
  scene.add("strands", fan(5));  // gives the frustum a scale
  scene.add("rig", rig);
  ViewSettings settings;
  settings.show_grid = settings.show_axes = false;
  OrbitCamera orbit;
  orbit.target = {0, 0, 0.9f};
  orbit.distance = 0.6f;
  engine_->render(scene, orbit.view(160, 120), settings);
  const Image8 with_image = engine_->read_pixels();
  std::size_t green_pixels = 0;
  for (std::size_t i = 0; i < with_image.pixels.size(); i += 4)
    if (with_image.pixels[i + 1] > 200 && with_image.pixels[i] < 40 &&
        with_image.pixels[i + 2] < 40)
      ++green_pixels;
  EXPECT_GT(green_pixels, 50u);
  settings.show_cameras = false;
  engine_->render(scene, orbit.view(160, 120), settings);
  const Image8 without = engine_->read_pixels();
  EXPECT_NE(with_image.pixels, without.pixels);
}

TEST_F(GlEngineTest, MissingShaderDirectoryIsAClearError) {
  try {
    create_gl_engine("/nonexistent/shaders");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/shaders/mesh.vert"), std::string::npos);
  }
}

}  // namespace
}  // namespace ss
