#include "core/capture/capture_scene.hpp"
#include "core/io/colmap_model.hpp"
#include "core/io/image_file.hpp"
#include "core/io/png_image.hpp"
#include "core/io/strand_file.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace fs = std::filesystem;

namespace ss {
namespace {

constexpr int kW = 8, kH = 6;

Image8 image(int channels, std::uint8_t value, int w = kW, int h = kH) {
  return {w, h, channels,
          std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * channels, value)};
}

void put(const fs::path& p, const Image8& img) {
  fs::create_directories(p.parent_path());
  write_png(p, img);
}

// Two views: view_000 with every plane, view_001 with broken ones.
fs::path make_capture(const std::string& name) {
  const fs::path d = test::fresh_output_dir("capture_scene", name);
  CameraRigData rig;
  for (int i = 0; i < 2; ++i) {
    Camera c;
    c.name = "view_00" + std::to_string(i) + ".png";
    c.width = kW;
    c.height = kH;
    c.fx = c.fy = 10;
    c.cx = 4;
    c.cy = 3;
    c.translation = Eigen::Vector3d(0, 0, 1);
    rig.cameras.push_back(c);
  }
  write_colmap_text(rig, d / "sparse" / "0");
  put(d / "images" / "view_000.png", image(3, 80));
  put(d / "images" / "view_001.png", image(3, 80));
  Image8 mask = image(3, 0);  // an RGB mask: grey weights decide
  for (int x = 0; x < 4; ++x)
    for (int c = 0; c < 3; ++c) mask.pixels[(static_cast<std::size_t>(kW) + x) * 3 + c] = 200;
  put(d / "masks" / "hair" / "view_000.png", mask);
  put(d / "masks" / "body" / "view_000.png", image(1, 255));
  Image8 bins = image(1, 45);
  bins.pixels[3] = 179;
  put(d / "orientation" / "view_000.png", bins);
  FloatImage var{kW, kH, std::vector<float>(kW * kH, 0.25f)};
  fs::create_directories(d / "variance");
  write_float_tiff(d / "variance" / "view_000.tiff", var);
  put(d / "masks" / "hair" / "view_001.png", image(1, 255, 5, 5));  // wrong size
  Image8 bad_bins = image(1, 10);
  bad_bins.pixels[7] = 200;
  put(d / "orientation" / "view_001.png", bad_bins);
  var.pixels[2] = std::nanf("");
  write_float_tiff(d / "variance" / "view_001.tiff", var);
  write_strands(d / "strands.hair",
                StrandSetData::from_polylines(
                    {{{0, 0, 0}, {0, -0.1f, 0}}, {{0.01f, 0, 0}, {0.01f, -0.1f, 0}}}));
  return d;
}

TEST(CaptureScene, ReadsPlanesInTheirUnits) {
  const CaptureFolder folder = scan_capture_folder(make_capture("planes"));
  std::vector<std::string> problems;
  const CaptureViewPlaneFiles p = read_capture_view_planes(folder, 0, problems);
  EXPECT_TRUE(problems.empty());
  ASSERT_TRUE(p.hair_mask && p.body_mask && p.orientation && p.variance);
  EXPECT_EQ(p.hair_mask->semantic, ImageSemantic::Mask);
  EXPECT_EQ(p.body_mask->semantic, ImageSemantic::BodyMask);
  EXPECT_EQ(p.hair_mask->pixels[kW + 1], 1.f);
  EXPECT_EQ(p.hair_mask->pixels[0], 0.f);
  EXPECT_FLOAT_EQ(p.orientation->pixels[0], 45.f * std::numbers::pi_v<float> / 180.f);
  EXPECT_FLOAT_EQ(p.orientation->pixels[3], 179.f * std::numbers::pi_v<float> / 180.f);
  EXPECT_FLOAT_EQ(p.variance->pixels[5], 0.25f);
  EXPECT_EQ(p.variance->camera_index, 0);
}

TEST(CaptureScene, BadPlanesAreReportedAndLeftOut) {
  const CaptureFolder folder = scan_capture_folder(make_capture("bad"));
  std::vector<std::string> problems;
  const CaptureViewPlaneFiles p = read_capture_view_planes(folder, 1, problems);
  EXPECT_FALSE(p.hair_mask);
  EXPECT_FALSE(p.orientation);
  EXPECT_FALSE(p.variance);
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_NE(problems[0].find("view_001.png: is 5x5 but camera 'view_001.png' is 8x6"),
            std::string::npos);
  EXPECT_NE(problems[1].find("above the largest bin 179"), std::string::npos);
  EXPECT_NE(problems[2].find("not a finite, non-negative variance"), std::string::npos);
}

TEST(CaptureScene, AddsNodesAndFindsLayersPerCamera) {
  const CaptureFolder folder = scan_capture_folder(make_capture("nodes"));
  Scene scene;
  std::vector<std::string> problems;
  std::vector<double> fractions;
  const CaptureNodes nodes = add_capture_to_scene(scene, folder, problems, [&](double f) {
    fractions.push_back(f);
    return true;
  });
  EXPECT_EQ(problems.size(), 3u);
  ASSERT_TRUE(nodes.rig);
  EXPECT_EQ(scene.children(nodes.rig).size(), 4u);
  ASSERT_TRUE(nodes.ground_truth);
  EXPECT_TRUE(scene.find(nodes.ground_truth)->visible);
  EXPECT_EQ(scene.find(nodes.ground_truth)->as<StrandSetData>()->strand_count(), 2u);
  EXPECT_FALSE(nodes.head);
  EXPECT_EQ(fractions.back(), 1.0);
  const CameraLayers l0 = find_camera_layers(scene, nodes.rig, 0);
  EXPECT_TRUE(l0.hair_mask && l0.body_mask && l0.orientation && l0.variance);
  EXPECT_EQ(scene.find(l0.orientation_node)->name, "view_000 orientation");
  const CameraLayers l1 = find_camera_layers(scene, nodes.rig, 1);
  EXPECT_FALSE(l1.hair_mask || l1.orientation || l1.variance);

  // Replacing keeps the node; a new camera's layer gets a new node.
  ImageLayerData again = *l0.orientation;
  again.pixels.assign(again.pixels.size(), 0.f);
  EXPECT_EQ(set_camera_layer(scene, nodes.rig, again), l0.orientation_node);
  EXPECT_EQ(find_camera_layers(scene, nodes.rig, 0).orientation->pixels[0], 0.f);
  again.camera_index = 1;
  const NodeId added = set_camera_layer(scene, nodes.rig, again);
  EXPECT_NE(added, l0.orientation_node);
  EXPECT_EQ(find_camera_layers(scene, nodes.rig, 1).orientation_node, added);

  Scene untouched;
  EXPECT_THROW(add_capture_to_scene(untouched, folder, problems, [](double) { return false; }),
               std::runtime_error);
  EXPECT_EQ(untouched.size(), 0u);
}

}  // namespace
}  // namespace ss
