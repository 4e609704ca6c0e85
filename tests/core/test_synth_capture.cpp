// Tests of the synthetic capture: the camera layout and the folder write_synthetic_capture
// writes, read back with the capture readers.
#include "core/synthetic/synth_capture.hpp"

#include "core/capture/capture_folder.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/colmap_model.hpp"
#include "core/io/file_error.hpp"
#include "core/io/hair_file.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/png_image.hpp"
#include "core/synthetic/hairstyle.hpp"
#include "core/synthetic/head_mesh.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace ss::synthetic {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180;

TEST(SynthCaptureCameras, SpiralAroundTheTarget) {
  const Eigen::Vector3d target(0.01, -0.05, 0.02);
  const double radius = 0.3, fov = 38 * kDeg;
  const CameraRigData rig = make_capture_cameras(32, 640, 480, target, radius, fov);
  ASSERT_EQ(rig.cameras.size(), 32u);
  const double f = 240 / std::tan(0.5 * fov);
  const double distance = radius / std::sin(std::atan(0.7 * std::tan(0.5 * fov)));
  double previous_height = 2;
  int quadrant[4] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    const Camera& c = rig.cameras[i];
    SCOPED_TRACE(c.name);
    char name[32];
    std::snprintf(name, sizeof name, "view_%03zu.png", i);
    EXPECT_EQ(c.name, name);
    EXPECT_EQ(c.model, CameraModel::Pinhole);
    EXPECT_EQ(c.width, 640);
    EXPECT_EQ(c.height, 480);
    EXPECT_NEAR(c.fx, f, 1e-9);
    EXPECT_NEAR(c.fy, f, 1e-9);
    EXPECT_DOUBLE_EQ(c.cx, 320);
    EXPECT_DOUBLE_EQ(c.cy, 240);
    // Looks at the target from the same distance.
    const Eigen::Vector2d t = c.project(target);
    EXPECT_NEAR(t.x(), 320, 1e-6);
    EXPECT_NEAR(t.y(), 240, 1e-6);
    const Eigen::Vector3d offset = c.center() - target;
    EXPECT_NEAR(offset.norm(), distance, 1e-9);
    // The sphere's silhouette spans 70 % of the smaller side: its tangent rays meet the image
    // 0.7 * 240 pixels from the centre.
    const double silhouette = f * std::tan(std::asin(radius / distance));
    EXPECT_NEAR(silhouette, 0.7 * 240, 1e-6);
    // No roll: the image x axis is horizontal and up is up.
    const Eigen::Matrix3d r = c.rotation.toRotationMatrix();
    EXPECT_NEAR(r(0, 1), 0, 1e-12);
    EXPECT_LT(c.project(target + Eigen::Vector3d(0, 0.05, 0)).y(), 240);
    // Heights fall from near the top to the lowest elevation, azimuths go all round.
    const double height = offset.normalized().y();
    EXPECT_LT(height, previous_height);
    EXPECT_GE(height, -0.5);
    previous_height = height;
    const double azimuth = std::atan2(offset.x(), offset.z());
    ++quadrant[std::min(3, static_cast<int>((azimuth + M_PI) / (M_PI / 2)))];
  }
  EXPECT_GT((rig.cameras.front().center() - target).normalized().y(), 0.95);
  EXPECT_LT((rig.cameras.back().center() - target).normalized().y(), -0.45);
  for (int q : quadrant) EXPECT_GE(q, 6);

  const CameraRigData again = make_capture_cameras(32, 640, 480, target, radius, fov);
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    EXPECT_EQ(again.cameras[i].rotation.coeffs(), rig.cameras[i].rotation.coeffs());
    EXPECT_EQ(again.cameras[i].translation, rig.cameras[i].translation);
  }
  const CameraRigData many = make_capture_cameras(1001, 8, 8, target, radius, fov);
  EXPECT_EQ(many.cameras.front().name, "view_0000.png");
  EXPECT_EQ(many.cameras.back().name, "view_1000.png");
  EXPECT_EQ(make_capture_cameras(1, 8, 8, target, radius, fov).cameras.size(), 1u);
}

TEST(SynthCaptureCameras, RejectsBadParameters) {
  const Eigen::Vector3d t = Eigen::Vector3d::Zero();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(make_capture_cameras(0, 8, 8, t, 1, 0.5), std::invalid_argument);
  EXPECT_THROW(make_capture_cameras(10001, 8, 8, t, 1, 0.5), std::invalid_argument);
  EXPECT_THROW(make_capture_cameras(4, 0, 8, t, 1, 0.5), std::invalid_argument);
  EXPECT_THROW(make_capture_cameras(4, 8, 16385, t, 1, 0.5), std::invalid_argument);
  EXPECT_THROW(make_capture_cameras(4, 8, 8, {nan, 0, 0}, 1, 0.5), std::invalid_argument);
  EXPECT_THROW(make_capture_cameras(4, 8, 8, t, 0, 0.5), std::invalid_argument);
  EXPECT_THROW(make_capture_cameras(4, 8, 8, t, 1, 0), std::invalid_argument);
  EXPECT_THROW(make_capture_cameras(4, 8, 8, t, 1, M_PI), std::invalid_argument);
  EXPECT_THROW(make_capture_cameras(4, 8, 8, t, 1, 0.5, 0), std::invalid_argument);
  EXPECT_THROW(make_capture_cameras(4, 8, 8, t, 1, 0.5, 1.1), std::invalid_argument);
  EXPECT_THROW(make_capture_cameras(4, 8, 8, t, 1, 0.5, 0.7, 1), std::invalid_argument);
  EXPECT_THROW(make_capture_cameras(4, 8, 8, t, 1, 0.5, 0.7, -1.5), std::invalid_argument);
}

SynthCaptureOptions small_capture(const fs::path& out) {
  SynthCaptureOptions o;
  o.out = out;
  o.views = 4;
  o.width = 128;
  o.height = 128;
  o.style = HairPreset::Wavy;
  o.seed = 3;
  o.strands = 300;
  return o;
}

TEST(SynthCapture, WritesAFolderThatReadsBack) {
  const fs::path out = test::absent_output_path("synth_capture", "small");
  SynthCaptureOptions o = small_capture(out);
  std::vector<double> fractions;
  o.on_progress = [&](double f, const std::string& status) {
    fractions.push_back(f);
    EXPECT_FALSE(status.empty());
  };
  const SynthCaptureResult result = write_synthetic_capture(o);
  EXPECT_FALSE(result.cancelled);
  EXPECT_EQ(result.views_written, 4);
  EXPECT_EQ(result.strands, 300u);
  EXPECT_EQ(result.points, 300u * 100u);
  ASSERT_EQ(result.rig.cameras.size(), 4u);
  ASSERT_FALSE(fractions.empty());
  for (std::size_t i = 1; i < fractions.size(); ++i) EXPECT_GE(fractions[i], fractions[i - 1]);
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);

  // The ground truth: exactly the demo scene's head and hair for this seed.
  HeadParams head_params;
  head_params.seed = 3;
  const MeshData head = make_head_bust(head_params);
  HairParams hair_params_ = hair_params(HairPreset::Wavy);
  hair_params_.seed = 3;
  hair_params_.head = head_params;
  hair_params_.strands = 300;
  const StrandSetData hair = grow_hairstyle(head, hair_params_);
  const StrandSetData stored = hair_to_strands(read_hair_file(out / "strands.hair"));
  EXPECT_EQ(stored.offsets, hair.offsets);
  EXPECT_EQ(stored.positions, hair.positions);
  const MeshData mesh = read_mesh_file(out / "head.obj");
  ASSERT_EQ(mesh.mesh.n_vertices(), head.mesh.n_vertices());
  EXPECT_EQ(mesh.mesh.n_faces(), head.mesh.n_faces());
  for (std::size_t v = 0; v < head.mesh.n_vertices(); v += 97) {
    const TriMesh::VertexHandle vh(static_cast<int>(v));
    EXPECT_LT((mesh.mesh.point(vh) - head.mesh.point(vh)).norm(), 1e-6f);
  }

  // The cameras, as COLMAP reads them.
  const ColmapModel model = read_colmap_model(out / "sparse" / "0", out / "images");
  ASSERT_EQ(model.rig.cameras.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const Camera& c = model.rig.cameras[i];
    const Camera& w = result.rig.cameras[i];
    SCOPED_TRACE(c.name);
    EXPECT_EQ(c.name, "view_00" + std::to_string(i) + ".png");
    EXPECT_EQ(c.name, w.name);
    EXPECT_EQ(c.width, 128);
    EXPECT_EQ(c.height, 128);
    EXPECT_NEAR(c.fx, w.fx, 1e-9);
    EXPECT_LT((c.center() - w.center()).norm(), 1e-9);
    EXPECT_EQ(fs::path(c.image_path), out / "images" / c.name);
    EXPECT_EQ(w.image_path, c.image_path);

    const Image8 rgb = read_png8(c.image_path);
    EXPECT_EQ(rgb.width, 128);
    EXPECT_EQ(rgb.height, 128);
    EXPECT_EQ(rgb.channels, 3);
    std::size_t counts[2] = {0, 0};
    int which = 0;
    for (const fs::path& mask_path :
         {out / "masks" / "hair" / c.name, out / "masks" / "body" / c.name}) {
      const Image8 mask = read_png8(mask_path);
      EXPECT_EQ(mask.width, 128);
      EXPECT_EQ(mask.height, 128);
      EXPECT_EQ(mask.channels, 1);
      for (auto v : mask.pixels) {
        EXPECT_TRUE(v == 0 || v == 255);
        counts[which] += v == 255;
      }
      ++which;
    }
    EXPECT_GT(counts[0], 200u);  // hair
    EXPECT_GT(counts[1], 500u);  // head and bust
    // The cameras see the head and all of the hair.
    const Eigen::Vector2d centre = c.project(Eigen::Vector3d::Zero());
    EXPECT_GT(centre.x(), 0.25 * 128);
    EXPECT_LT(centre.x(), 0.75 * 128);
    EXPECT_GT(centre.y(), 0.2 * 128);
    EXPECT_LT(centre.y(), 0.8 * 128);
    std::size_t inside = 0;
    for (Eigen::Index p = 0; p < hair.positions.rows(); ++p) {
      const Eigen::Vector2d q = c.project(hair.positions.row(p).transpose().cast<double>());
      inside += q.x() >= 0 && q.x() < 128 && q.y() >= 0 && q.y() < 128;
    }
    EXPECT_EQ(inside, static_cast<std::size_t>(hair.positions.rows()));
  }

  const auto meta = nlohmann::json::parse(read_file_bytes(out / "capture.json"));
  EXPECT_EQ(meta["format"], "strand-studio-capture");
  EXPECT_EQ(meta["version"], 1);
  EXPECT_EQ(meta["units"], "m");
  EXPECT_EQ(meta["up"], "y");
  EXPECT_EQ(meta["source"], "synth-capture");
  EXPECT_EQ(meta["style"], "wavy");
  EXPECT_EQ(meta["seed"], 3);
  EXPECT_EQ(meta["views"], 4);
  EXPECT_EQ(meta["size"], nlohmann::json::array({128, 128}));

  // The capture folder reader opens it with every layer.
  const CaptureFolder folder = scan_capture_folder(out);
  EXPECT_TRUE(folder.problems.empty()) << folder.problems.front();
  ASSERT_EQ(folder.views.size(), 4u);
  for (const CaptureViewFiles& v : folder.views) {
    EXPECT_FALSE(v.image.empty()) << v.name;
    EXPECT_FALSE(v.hair_mask.empty()) << v.name;
    EXPECT_FALSE(v.body_mask.empty()) << v.name;
  }
  EXPECT_EQ(folder.ground_truth, out / "strands.hair");
  EXPECT_EQ(folder.head_mesh, out / "head.obj");
}

TEST(SynthCapture, SameFilesForAnyThreadCount) {
  SynthCaptureOptions o = small_capture(test::absent_output_path("synth_capture", "parallel"));
  o.views = 3;
  o.width = 96;
  o.height = 72;
  o.style = HairPreset::Curly;
  write_synthetic_capture(o);
  const fs::path parallel = o.out;
  o.out = test::absent_output_path("synth_capture", "serial");
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    write_synthetic_capture(o);
  }
  std::size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(parallel)) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), parallel);
    EXPECT_EQ(read_file_bytes(entry.path()), read_file_bytes(o.out / rel)) << rel;
    ++files;
  }
  // 3 x (image, hair mask, body mask), 3 COLMAP files, strands, head, true head, capture.json.
  EXPECT_EQ(files, 16u);
}

TEST(SynthCapture, CancelStopsBetweenViews) {
  SynthCaptureOptions o = small_capture(test::absent_output_path("synth_capture", "cancelled"));
  o.views = 6;
  JobProgress progress;
  o.progress = &progress;
  // Cancel as soon as the first view is written.
  o.on_progress = [&](double, const std::string& status) {
    if (status.rfind("view", 0) == 0) progress.request_cancel();
  };
  // A capture.json left from an earlier, finished capture must not survive.
  fs::create_directories(o.out);
  write_file_atomic(o.out / "capture.json", std::string("{}"));
  const SynthCaptureResult result = write_synthetic_capture(o);
  EXPECT_TRUE(result.cancelled);
  EXPECT_GE(result.views_written, 1);
  EXPECT_LT(result.views_written, 6);
  EXPECT_FALSE(fs::exists(o.out / "capture.json"));
  EXPECT_TRUE(fs::exists(o.out / "strands.hair"));
  EXPECT_EQ(progress.status(), "cancelled");

  // Cancelled before it starts: no view at all.
  JobProgress early;
  early.request_cancel();
  o.progress = &early;
  o.on_progress = nullptr;
  o.out = test::absent_output_path("synth_capture", "cancelled_early");
  const SynthCaptureResult none = write_synthetic_capture(o);
  EXPECT_TRUE(none.cancelled);
  EXPECT_EQ(none.views_written, 0);
  EXPECT_FALSE(fs::exists(o.out / "images" / "view_000.png"));
}

TEST(SynthCapture, RejectsBadOptions) {
  SynthCaptureOptions o = small_capture(test::absent_output_path("synth_capture", "bad"));
  SynthCaptureOptions bad = o;
  bad.out.clear();
  EXPECT_THROW(write_synthetic_capture(bad), std::invalid_argument);
  bad = o;
  bad.views = 0;
  EXPECT_THROW(write_synthetic_capture(bad), std::invalid_argument);
  bad = o;
  bad.width = 0;
  EXPECT_THROW(write_synthetic_capture(bad), std::invalid_argument);
  bad = o;
  bad.fill = 2;
  EXPECT_THROW(write_synthetic_capture(bad), std::invalid_argument);
  bad = o;
  bad.render.samples = 0;
  EXPECT_THROW(write_synthetic_capture(bad), std::invalid_argument);
  // The output is an existing file.
  const fs::path file = test::output_dir("synth_capture") / "a_file";
  write_file_atomic(file, std::string("x"));
  bad = o;
  bad.out = file;
  try {
    write_synthetic_capture(bad);
    FAIL() << "wrote into a file";
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), file);
  }
}

}  // namespace
}  // namespace ss::synthetic
