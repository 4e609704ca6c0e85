// Snapshots of the demo in every workspace against tests/golden/. Regenerate after an intended
// visual change with SS_UPDATE_GOLDENS=1 (then review the images before committing them).
#include <gtest/gtest.h>

#include "app/headless.hpp"
#include "app/workspace_registry.hpp"
#include "core/io/gltf_export.hpp"
#include "core/io/image_compare.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/strand_file.hpp"
#include "core/scan/tof_capture_io.hpp"
#include "core/scan/tof_simulator.hpp"
#include "core/synthetic/demo_scene.hpp"
#include "core/synthetic/synth_capture.hpp"
#include "support/damaged_png.hpp"
#include "support/synthetic_capture.hpp"
#include "support/test_paths.hpp"

namespace ss {
namespace {

constexpr int kWidth = 960, kHeight = 540;

void check_golden(const SnapshotRequest& request, const std::string& name) {
  const Image8 image = render_snapshot(request);
  ASSERT_EQ(image.width, request.width);
  ASSERT_EQ(image.height, request.height);
  const auto golden = test::golden_dir() / (name + ".png");
  const std::string problem =
      check_against_golden(image, golden, test::output_dir("snapshots"), name, 8, 0.003);
  EXPECT_TRUE(problem.empty()) << problem;
}

class GoldenWorkspace : public ::testing::TestWithParam<Workspace> {};

TEST_P(GoldenWorkspace, DemoWithUiMatchesGolden) {
  SnapshotRequest request;
  request.demo = "wavy";
  request.workspace = GetParam();
  request.width = kWidth;
  request.height = kHeight;
  check_golden(request, std::string("demo_") + workspace_id(GetParam()));
}

INSTANTIATE_TEST_SUITE_P(Workspaces, GoldenWorkspace, ::testing::ValuesIn(all_workspaces()),
                         [](const auto& info) { return std::string(workspace_name(info.param)); });

TEST(GoldenSnapshot, CurlyThroughRigCameraWithoutUi) {
  SnapshotRequest request;
  request.demo = "curly";
  request.workspace = Workspace::Capture;
  request.camera = 3;
  request.width = 640;
  request.height = 480;
  request.ui = false;
  check_golden(request, "curly_camera3_no_ui");
}

TEST(GoldenSnapshot, StraightOrbitRibbons) {
  SnapshotRequest request;
  request.demo = "straight";
  request.workspace = Workspace::Groom;
  request.orbit = Eigen::Vector3f(150.f, 20.f, 0.9f);
  request.width = 640;
  request.height = 480;
  request.ui = false;
  check_golden(request, "straight_orbit_back_no_ui");
}

TEST(GoldenSnapshot, AnimateShakeFrameWithTrails) {
  SnapshotRequest request;
  request.demo = "wavy";
  request.workspace = Workspace::Animate;
  request.animate_frame = 40;
  request.track = "shake";
  request.trails = true;
  request.width = kWidth;
  request.height = kHeight;
  check_golden(request, "animate_shake_frame40");
}

TEST(GoldenSnapshot, StraightAsGaussiansWithMipFilter) {
  SnapshotRequest request;
  request.demo = "straight";
  request.workspace = Workspace::Groom;
  request.orbit = Eigen::Vector3f(30.f, 10.f, 2.5f);  // zoomed out: strands well under a pixel
  request.strand_style = StrandStyle::Gaussians;
  request.width = 480;
  request.height = 360;
  request.ui = false;
  check_golden(request, "straight_gaussians_mip");
}

// A small synthetic capture, made once per test process.
const std::filesystem::path& small_capture() {
  static const std::filesystem::path dir = [] {
    const auto d = test::own_output_dir("snapshot_capture") / "capture";
    std::filesystem::remove_all(d);
    synthetic::SynthCaptureOptions options;
    options.out = d;
    options.views = 4;
    options.width = options.height = 256;
    options.strands = 3000;
    synthetic::write_synthetic_capture(options);
    return d;
  }();
  return dir;
}

TEST(GoldenSnapshot, ScanViewOfAReducedSimulatedCapture) {
  const auto dir = test::output_dir("snapshot_scan") / "capture";
  std::filesystem::remove_all(dir);
  scan::TofSimOptions o;
  o.views = 4;
  o.frames = 6;
  o.strands = 1500;
  scan::write_tof_capture(scan::simulate_tof_capture(o), dir);
  SnapshotRequest request;
  request.scan = dir;
  request.scan_iterations = 3;
  request.workspace = Workspace::Scan;
  request.width = kWidth;
  request.height = kHeight;
  check_golden(request, "scan_view");
}

TEST(GoldenSnapshot, FitViewPausedMidRun) {
  SnapshotRequest request;
  request.capture = small_capture();
  request.workspace = Workspace::Fit;
  request.fit_iteration = 6;
  request.fit_strands = 500;
  request.width = kWidth;
  request.height = kHeight;
  check_golden(request, "fit_view_iteration6");
}

TEST(GoldenSnapshot, FitViewComparesTwoStrandSets) {
  // Another tool's fit: the ground truth with every point but the root 6 mm to the side, as the
  // point-only PLY such tools write.
  StrandSetData other = read_strands(small_capture() / "strands.hair", {1.0f, 'y'});
  for (std::size_t s = 0; s < other.strand_count(); ++s)
    for (std::uint32_t p = other.offsets[s] + 1; p < other.offsets[s + 1]; ++p)
      other.positions(p, 0) += 0.006f;
  const auto file = test::output_dir("snapshot_compare") / "other_fit.ply";
  write_strands(file, other);
  SnapshotRequest request;
  request.capture = small_capture();
  request.imports = {file};
  request.workspace = Workspace::Fit;
  request.score_sets = true;
  request.width = kWidth;
  request.height = kHeight;
  check_golden(request, "fit_view_compare_sets");
}

TEST(GoldenSnapshot, CaptureCameraImageWithOrientationMap) {
  SnapshotRequest request;
  request.capture = small_capture();
  request.workspace = Workspace::Capture;
  request.image_view = true;
  request.camera = 1;
  request.compute_maps = true;
  request.layers.photo = true;
  request.layers.orientation = true;
  request.layers.opacity = 0.8f;
  request.width = kWidth;
  request.height = kHeight;
  check_golden(request, "capture_orientation_view1");
}

// A layer the snapshot cannot draw is said on stderr, naming the file, not dropped silently.
TEST(Snapshot, DamagedMaskIsSaidNotDropped) {
  const auto capture = test::write_test_capture(
      test::output_dir("snapshot_damaged_mask") / "capture", 2, 64, 64, 200);
  const auto mask = capture / "masks" / "hair" / "view_000.png";
  test::damage_png_image_data(mask);
  SnapshotRequest request;
  request.capture = capture;
  request.workspace = Workspace::Capture;
  request.image_view = true;
  request.camera = 0;
  request.layers.photo = true;
  request.layers.hair_mask = true;
  request.width = 320;
  request.height = 240;
  testing::internal::CaptureStderr();
  (void)render_snapshot(request);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(err.find("libpng error"), std::string::npos) << err;
  EXPECT_EQ(err.rfind("strand-studio snapshot: warning: " + mask.string() + "@", 0), 0u) << err;
  EXPECT_NE(err.find(": the compressed PNG image data is damaged (libpng: IDAT: "),
            std::string::npos)
      << err;
  EXPECT_NE(err.find(" (hair mask of camera 'view_000.png' left out)\n"), std::string::npos) << err;
}

TEST(GoldenSnapshot, CaptureOrientationErrorOfTheTruth) {
  SnapshotRequest request;
  request.capture = small_capture();
  request.workspace = Workspace::Capture;
  request.image_view = true;
  request.camera = 2;
  request.compute_maps = true;
  request.layers = {};
  request.layers.photo = false;
  request.layers.error = true;
  request.layers.silhouette = true;
  request.width = kWidth;
  request.height = kHeight;
  check_golden(request, "capture_error_view2");
}

TEST(GoldenSnapshot, GroomWithGuidesAndFibres) {
  SnapshotRequest request;
  request.demo = "wavy";
  request.workspace = Workspace::Groom;
  request.fibres = true;
  request.orbit = Eigen::Vector3f(35.f, 10.f, 1.1f);
  request.width = kWidth;
  request.height = kHeight;
  check_golden(request, "groom_fibres");
}

TEST(Snapshot, IsDeterministic) {
  SnapshotRequest request;
  request.demo = "wavy";
  request.width = 320;
  request.height = 240;
  const Image8 a = render_snapshot(request);
  const Image8 b = render_snapshot(request);
  EXPECT_EQ(a.pixels, b.pixels);
}

TEST(Snapshot, ImportsFilesIntoAnEmptyScene) {
  const auto dir = test::output_dir("snapshot_import");
  Scene demo;
  synthetic::build_demo_scene(demo, synthetic::HairPreset::Straight, 1);
  write_mesh_file(dir / "head.obj", *demo.first_of_kind(NodeKind::Mesh)->as<MeshData>());
  write_gltf(dir / "hair.glb", demo, {false, true, false, false});
  SnapshotRequest request;
  request.imports = {dir / "head.obj", dir / "hair.glb"};
  request.width = 96;
  request.height = 64;
  request.ui = false;
  const Image8 image = render_snapshot(request);
  EXPECT_EQ(image.width, 96);
  request.imports.push_back(dir / "missing.stl");
  try {
    render_snapshot(request);
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("missing.stl"), std::string::npos) << e.what();
  }
}

TEST(Snapshot, RejectsBadRequests) {
  SnapshotRequest request;
  request.demo = "frizzy";
  request.width = 64;
  request.height = 64;
  EXPECT_THROW(render_snapshot(request), std::exception);
  request.demo = "wavy";
  request.camera = 99;
  EXPECT_THROW(render_snapshot(request), std::runtime_error);
  request.camera = -1;
  request.width = 4;
  EXPECT_THROW(render_snapshot(request), std::runtime_error);
}

}  // namespace
}  // namespace ss
