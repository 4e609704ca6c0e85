// Reading a capture folder for a fit: computed maps, the head labelled from the masks, bad input.
#include "core/fit/fit_capture.hpp"
#include "core/io/image_file.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/png_image.hpp"
#include "support/synthetic_capture.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace fs = std::filesystem;

namespace ss::fit {
namespace {

// A fresh copy of a tiny synthetic capture (written once per run).
fs::path capture_copy(const std::string& name) {
  static const fs::path master = [] {
    return test::write_test_capture(test::own_output_dir("fit_capture") / "master", 8, 96, 72, 200);
  }();
  const fs::path dir = test::output_dir("fit_capture") / name;
  fs::remove_all(dir);
  fs::copy(master, dir, fs::copy_options::recursive);
  return dir;
}

std::string error_of(const fs::path& dir, const FitCaptureOptions& options = {}) {
  try {
    load_fit_capture(dir, options);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(FitCapture, ComputesMissingMapsAndLabelsTheHeadFromTheMasks) {
  const fs::path dir = capture_copy("ok");
  const FitCapture c = load_fit_capture(dir);
  ASSERT_EQ(c.views.size(), 8u);
  for (const FitViewInput& v : c.views) {
    EXPECT_EQ(v.camera.width, 96);
    EXPECT_EQ(v.angle.size(), 96u * 72u);
    EXPECT_EQ(v.variance.size(), 96u * 72u);
    EXPECT_EQ(v.hair_mask.size(), 96u * 72u);
    EXPECT_FALSE(v.body_mask.empty());
    for (float a : v.angle) EXPECT_TRUE(a >= 0 && a < M_PI);
  }
  ASSERT_TRUE(c.head);
  EXPECT_GT(c.head->count_label(RegionLabel::Scalp), 0u);
  EXPECT_EQ(c.ground_truth, dir / "strands.hair");
  // head.obj has no labels: it is aligned to the capture and its scalp found in the masks.
  ASSERT_GE(c.notes.size(), 2u);
  EXPECT_NE(c.notes[0].find("computed orientation maps for 8 of 8 views"), std::string::npos);
  EXPECT_NE(c.notes[1].find("head.obj aligned to the visual hull"), std::string::npos)
      << c.notes[1];
  // Without computing, the missing maps are an error naming the photo.
  FitCaptureOptions strict;
  strict.compute_missing_maps = false;
  const std::string e = error_of(dir, strict);
  EXPECT_NE(e.find("view_000.png"), std::string::npos) << e;
  EXPECT_NE(e.find("no orientation map"), std::string::npos) << e;
}

TEST(FitCapture, MapsWithoutMasksAreAnError) {
  const fs::path dir = capture_copy("no_mask");
  fs::remove(dir / "masks" / "hair" / "view_001.png");
  const std::string e = error_of(dir);
  EXPECT_NE(e.find("view_001"), std::string::npos) << e;
  EXPECT_NE(e.find("no hair mask"), std::string::npos) << e;
}

TEST(FitCapture, ImagesOfAnotherSizeAreAnError) {
  const fs::path dir = capture_copy("size");
  Image8 small;
  small.width = 32;
  small.height = 32;
  small.channels = 3;
  small.pixels.assign(32 * 32 * 3, 90);
  write_png(dir / "images" / "view_002.png", small);
  const std::string e = error_of(dir);
  EXPECT_NE(e.find("view_002.png"), std::string::npos) << e;
  EXPECT_NE(e.find("32x32"), std::string::npos) << e;
}

TEST(FitCapture, NanInAMapIsAnError) {
  const fs::path dir = capture_copy("nan");
  Image8 bins;
  bins.width = 96;
  bins.height = 72;
  bins.channels = 1;
  bins.pixels.assign(96 * 72, 10);
  fs::create_directories(dir / "orientation");
  fs::create_directories(dir / "variance");
  write_png(dir / "orientation" / "view_000.png", bins);
  FloatImage var;
  var.width = 96;
  var.height = 72;
  var.pixels.assign(96 * 72, 0.1f);
  var.pixels[100] = NAN;
  write_float_tiff(dir / "variance" / "view_000.tiff", var);
  const std::string e = error_of(dir);
  EXPECT_NE(e.find("view_000.tiff"), std::string::npos) << e;
}

TEST(FitCapture, EmptyScalpIsAnErrorAndAMissingHeadIsBuilt) {
  const fs::path dir = capture_copy("scalp");
  MeshData bald = read_mesh_file(dir / "head.obj");
  bald.labels.assign(bald.mesh.n_vertices(), static_cast<std::uint8_t>(RegionLabel::Face));
  write_mesh_file(dir / "bald.ply", bald);
  FitCaptureOptions o;
  o.head_mesh = dir / "bald.ply";
  std::string e = error_of(dir, o);
  EXPECT_NE(e.find("bald.ply"), std::string::npos) << e;
  EXPECT_NE(e.find("empty scalp"), std::string::npos) << e;
  // Without head.obj the template is fitted to the masks; without body masks nothing tells
  // the head from the hair.
  fs::remove(dir / "head.obj");
  const FitCapture built = load_fit_capture(dir);
  ASSERT_TRUE(built.head);
  EXPECT_GT(built.head->count_label(RegionLabel::Scalp), 0u);
  EXPECT_NE(built.notes[1].find("template bust fitted"), std::string::npos) << built.notes[1];
  fs::remove_all(dir / "masks" / "body");
  e = error_of(dir);
  EXPECT_NE(e.find("no body masks"), std::string::npos) << e;
  EXPECT_NE(error_of(dir / "missing").find("missing"), std::string::npos);
}

}  // namespace
}  // namespace ss::fit
