#include "core/capture/capture_folder.hpp"
#include "core/io/colmap_model.hpp"
#include "core/io/file_error.hpp"
#include "core/io/png_image.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace fs = std::filesystem;

namespace ss {
namespace {

Camera camera(const std::string& name, double angle) {
  Camera c;
  c.name = name;
  c.model = CameraModel::Pinhole;
  c.width = 8;
  c.height = 6;
  c.fx = c.fy = 10;
  c.cx = 4;
  c.cy = 3;
  c.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()));
  c.translation = Eigen::Vector3d(0.1, -0.2, 2.0);
  return c;
}

void write_image(const fs::path& p, int channels = 3) {
  fs::create_directories(p.parent_path());
  Image8 image{8, 6, channels,
               std::vector<std::uint8_t>(static_cast<std::size_t>(48 * channels), 90)};
  write_png(p, image);
}

void write_text(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// Three cameras, two of which have images; one stray image; Neural Haircut mask names.
fs::path make_capture(const std::string& name) {
  const fs::path d = test::fresh_output_dir("capture_folder", name);
  CameraRigData rig;
  rig.cameras = {camera("view_000.png", 0.0), camera("view_001.png", 0.5),
                 camera("view_002.png", 1.0)};
  write_colmap_text(rig, d / "sparse" / "0");
  write_image(d / "images" / "view_000.png");
  write_image(d / "images" / "view_001.png");
  write_image(d / "images" / "stray.png");
  write_text(d / "images" / "notes.txt", "not an image");
  write_image(d / "hair_mask" / "view_000.png", 1);
  write_image(d / "hair_mask" / "ghost.png", 1);
  write_image(d / "masks" / "body" / "view_001.png", 1);
  write_image(d / "orientation" / "view_001.png", 1);
  write_text(d / "strands.hair", "");
  return d;
}

bool mentions(const std::vector<std::string>& problems, const std::string& what) {
  for (const std::string& p : problems)
    if (p.find(what) != std::string::npos) return true;
  return false;
}

TEST(CaptureFolder, MatchesFilesToCamerasByStem) {
  const fs::path d = make_capture("match");
  const CaptureFolder f = scan_capture_folder(d);
  ASSERT_EQ(f.rig.cameras.size(), 3u);
  ASSERT_EQ(f.views.size(), 3u);
  EXPECT_EQ(f.views[0].name, "view_000");
  EXPECT_EQ(f.views[0].image, d / "images" / "view_000.png");
  EXPECT_EQ(f.views[0].hair_mask, d / "hair_mask" / "view_000.png");
  EXPECT_TRUE(f.views[0].body_mask.empty());
  EXPECT_EQ(f.views[1].body_mask, d / "masks" / "body" / "view_001.png");
  EXPECT_EQ(f.views[1].orientation, d / "orientation" / "view_001.png");
  EXPECT_TRUE(f.views[2].image.empty());
  EXPECT_TRUE(f.rig.cameras[2].image_path.empty());
  EXPECT_EQ(f.rig.cameras[0].mask_path, (d / "hair_mask" / "view_000.png").string());
  EXPECT_EQ(f.camera_source, d / "sparse" / "0");
  EXPECT_EQ(f.ground_truth, d / "strands.hair");
  EXPECT_TRUE(f.head_mesh.empty());
  EXPECT_TRUE(mentions(f.problems, "view_002.png: missing"));
  EXPECT_TRUE(mentions(f.problems, "stray.png: no camera"));
  EXPECT_TRUE(mentions(f.problems, "notes.txt: not an image file"));
  EXPECT_TRUE(mentions(f.problems, "ghost.png: matches no view"));
  EXPECT_EQ(f.problems.size(), 4u);
}

TEST(CaptureFolder, UnitsAndUpAxisFromCaptureJson) {
  const fs::path d = make_capture("units");
  const CaptureFolder metres = scan_capture_folder(d);
  write_text(d / "capture.json",
             R"({"format": "strand-studio-capture", "units": "cm", "up": "z"})");
  const CaptureFolder f = scan_capture_folder(d);
  EXPECT_DOUBLE_EQ(f.scale, 0.01);
  EXPECT_EQ(f.up, 'z');
  for (std::size_t i = 0; i < f.rig.cameras.size(); ++i) {
    // The centre moves as a strand point would: scaled, then (x, y, z) -> (x, z, -y).
    const Eigen::Vector3d c = metres.rig.cameras[i].center() * 0.01;
    const Eigen::Vector3d expected(c.x(), c.z(), -c.y());
    EXPECT_LT((f.rig.cameras[i].center() - expected).norm(), 1e-12);
    // And a world point keeps its pixel.
    const Eigen::Vector3d p(0.3, -0.1, 0.2);
    const Eigen::Vector3d q = Eigen::Vector3d(p.x(), p.z(), -p.y()) * 0.01;
    EXPECT_LT((f.rig.cameras[i].project(q) - metres.rig.cameras[i].project(p)).norm(), 1e-9);
  }
  write_text(d / "capture.json", R"({"units": "furlong"})");
  try {
    scan_capture_folder(d);
    FAIL() << "bad units accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("capture.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("furlong"), std::string::npos);
  }
  write_text(d / "capture.json", "{ not json");
  EXPECT_THROW(scan_capture_folder(d), FileError);
}

TEST(CaptureFolder, BadCaptureJsonNamedInTheStudiosWords) {
  const fs::path d = make_capture("bad_json");
  const auto message = [&] {
    try {
      scan_capture_folder(d);
    } catch (const FileError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string file = (d / "capture.json").string();
  write_text(d / "capture.json", "{\"units\": \"cm\",\n \"scale\": 1e999}");
  EXPECT_EQ(message(), file + ": a number is out of range ('1e999')");
  write_text(d / "capture.json", "{\"units\": \"cm\",\n \"up\": z}");
  EXPECT_EQ(message(), file + ":2: not valid JSON at byte 23");
  write_text(d / "capture.json", "{\"units\": \"cm\",\n");
  EXPECT_EQ(message(), file + ":2: not valid JSON: the text ends before the JSON does (16 bytes)");
}

TEST(CaptureFolder, ClearErrorsForUnusableFolders) {
  auto message = [](const fs::path& d) {
    try {
      scan_capture_folder(d);
    } catch (const FileError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const fs::path none = test::fresh_output_dir("capture_folder", "none");
  EXPECT_NE(message(none / "missing").find("not a folder"), std::string::npos);
  EXPECT_NE(message(none).find("no images/ folder"), std::string::npos);
  write_image(none / "images" / "a.png");
  EXPECT_NE(message(none).find("no cameras"), std::string::npos);

  const fs::path orphan = make_capture("orphans");
  fs::remove_all(orphan / "images");
  write_image(orphan / "images" / "other.png");
  EXPECT_NE(message(orphan).find("none of the 3 cameras"), std::string::npos);

  // A model without images (for example an images.txt the reader found empty) says so.
  const fs::path empty = make_capture("empty_model");
  write_colmap_text(CameraRigData{}, empty / "sparse" / "0");
  EXPECT_EQ(message(empty),
            (empty / "sparse" / "0" / "images.txt").string() + ": no images in the model");

  const fs::path broken = make_capture("broken_model");
  write_text(broken / "sparse" / "0" / "cameras.txt", "1 FISHEYE 8 6 1 2 3\n");
  EXPECT_NE(message(broken).find("cameras.txt:1"), std::string::npos);
}

TEST(CaptureFolder, KnowsImageExtensions) {
  EXPECT_TRUE(is_image_file("a/b.PNG"));
  EXPECT_TRUE(is_image_file("x.jpeg"));
  EXPECT_TRUE(is_image_file("x.tif"));
  EXPECT_FALSE(is_image_file("x.txt"));
  EXPECT_FALSE(is_image_file("png"));
}

}  // namespace
}  // namespace ss
