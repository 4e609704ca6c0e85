// Snapshots of the demo in every workspace against tests/golden/. Regenerate after an intended
// visual change with SS_UPDATE_GOLDENS=1 (then review the images before committing them).
#include <gtest/gtest.h>

#include "app/headless.hpp"
#include "core/io/image_compare.hpp"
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

INSTANTIATE_TEST_SUITE_P(Workspaces, GoldenWorkspace, ::testing::ValuesIn(kWorkspaces),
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

TEST(Snapshot, IsDeterministic) {
  SnapshotRequest request;
  request.demo = "wavy";
  request.width = 320;
  request.height = 240;
  const Image8 a = render_snapshot(request);
  const Image8 b = render_snapshot(request);
  EXPECT_EQ(a.pixels, b.pixels);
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
