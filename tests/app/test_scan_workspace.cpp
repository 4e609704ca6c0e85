// The Scan workspace without a window: open a reduced simulated time-of-flight capture, scan it
// as a job, get the views and the mesh in the scene as one undo step, toggle registered /
// refined views outside the undo history, hand the mesh to Groom, and cancel a running scan.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "app/studio.hpp"
#include "app/workspaces/scan_workspace.hpp"
#include "core/scan/tof_capture_io.hpp"
#include "core/scan/tof_simulator.hpp"
#include "render/offscreen/offscreen_context.hpp"
#include "support/test_paths.hpp"

namespace fs = std::filesystem;

namespace ss {
namespace {

fs::path small_capture() {
  const auto d = test::own_output_dir("scan_workspace") / "capture";
  fs::remove_all(d);
  scan::TofSimOptions o;
  o.views = 4;
  o.frames = 6;
  o.strands = 1500;
  scan::write_tof_capture(scan::simulate_tof_capture(o), d);
  return d;
}

class ScanWorkspaceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    context_ = create_offscreen_context(64, 64);
    engine_ = create_gl_engine(fs::path(SS_SOURCE_DIR) / "resources" / "shaders");
    studio_ = std::make_unique<Studio>(*engine_, StudioOptions{});
    studio_->new_scene();
    studio_->module<ScanWorkspace>().open_scan_capture(small_capture());
    ScanViewState& st = studio_->module<ScanWorkspace>().state();
    st.options.max_refine_iterations = 2;
    st.options.poisson_depth = 7;
  }
  void TearDown() override {
    studio_.reset();
    engine_.reset();
    context_.reset();
  }
  void settle() {
    while (!studio_->jobs().idle() || studio_->module<ScanWorkspace>().busy()) {
      studio_->jobs().wait_all();
      studio_->tick(0.0, false);
    }
    studio_->tick(0.0, false);
  }
  std::unique_ptr<OffscreenContext> context_;
  std::unique_ptr<RenderEngine> engine_;
  std::unique_ptr<Studio> studio_;
};

TEST_F(ScanWorkspaceTest, ScansIntoTheSceneAsOneUndoStep) {
  ScanViewState& st = studio_->module<ScanWorkspace>().state();
  EXPECT_EQ(st.views, 4);
  EXPECT_TRUE(st.has_truth);
  EXPECT_EQ(studio_->workspace(), Workspace::Scan);
  studio_->module<ScanWorkspace>().start_scan();
  EXPECT_TRUE(studio_->module<ScanWorkspace>().busy());
  settle();
  ASSERT_TRUE(st.result) << (studio_->messages().empty() ? "" : studio_->messages().back().text);
  ASSERT_EQ(st.view_nodes.size(), 4u);
  const Scene& scene = studio_->scene();
  for (NodeId id : st.view_nodes) {
    ASSERT_TRUE(scene.contains(id));
    const auto mesh = scene.find(id)->as<MeshData>();
    ASSERT_TRUE(mesh);
    EXPECT_TRUE(mesh->display_color.has_value());
    EXPECT_GT(mesh->count_label(RegionLabel::Hair), 0u);
  }
  // Distinct colours per view.
  EXPECT_NE(*scene.find(st.view_nodes[0])->as<MeshData>()->display_color,
            *scene.find(st.view_nodes[1])->as<MeshData>()->display_color);
  ASSERT_TRUE(scene.contains(st.mesh_node));
  EXPECT_GT(scene.find(st.mesh_node)->as<MeshData>()->count_label(RegionLabel::Hair), 0u);
  EXPECT_EQ(studio_->undo().undo_label(), "Scan");

  // Registered / refined: the view nodes change, the undo history does not.
  const auto refined = scene.find(st.view_nodes[1])->as<MeshData>();
  const Transform refined_place = scene.find(st.view_nodes[1])->local;
  studio_->module<ScanWorkspace>().show_scan_refined(false);
  EXPECT_NE(scene.find(st.view_nodes[1])->as<MeshData>(), refined);
  EXPECT_FALSE(
      scene.find(st.view_nodes[1])->local.translation.isApprox(refined_place.translation, 1e-7f));
  EXPECT_EQ(studio_->undo().undo_label(), "Scan");
  studio_->module<ScanWorkspace>().show_scan_refined(true);
  EXPECT_EQ(scene.find(st.view_nodes[1])->as<MeshData>(), refined);

  // To Groom: the scan mesh is the visible surface.
  studio_->module<ScanWorkspace>().send_scan_to_groom();
  EXPECT_EQ(studio_->workspace(), Workspace::Groom);
  for (NodeId id : scene.nodes_of_kind(NodeKind::Mesh))
    EXPECT_EQ(scene.find(id)->visible, id == st.mesh_node) << scene.find(id)->name;
  studio_->undo().undo();
  studio_->undo().undo();
  EXPECT_FALSE(scene.contains(st.mesh_node));
}

TEST_F(ScanWorkspaceTest, CancelStopsTheScan) {
  studio_->module<ScanWorkspace>().state().options.max_refine_iterations = 15;
  studio_->module<ScanWorkspace>().start_scan();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto t0 = std::chrono::steady_clock::now();
  studio_->module<ScanWorkspace>().cancel_scan();
  settle();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 3.0);
  EXPECT_FALSE(studio_->module<ScanWorkspace>().busy());
  EXPECT_FALSE(studio_->module<ScanWorkspace>().state().result);
  EXPECT_EQ(studio_->scene().nodes_of_kind(NodeKind::Mesh).size(), 0u);
}

TEST_F(ScanWorkspaceTest, AFolderWithoutCaptureIsReported) {
  const std::size_t before = studio_->messages().size();
  studio_->module<ScanWorkspace>().open_scan_capture(test::output_dir("scan_workspace") /
                                                     "nothing-here");
  ASSERT_GT(studio_->messages().size(), before);
  EXPECT_EQ(studio_->messages().back().level, Message::Error);
  EXPECT_NE(studio_->messages().back().text.find("capture.json"), std::string::npos);
}

TEST_F(ScanWorkspaceTest, ABadCaptureJsonIsReportedInTheStudiosWords) {
  const auto dir = test::output_dir("scan_workspace") / "overflow";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "capture.json") << R"({"format": "strand-studio-tof", "version": 1e999})";
  const std::size_t before = studio_->messages().size();
  studio_->module<ScanWorkspace>().open_scan_capture(dir);
  ASSERT_GT(studio_->messages().size(), before);
  EXPECT_EQ(studio_->messages().back().text,
            "Scan: " + (dir / "capture.json").string() + ": a number is out of range ('1e999')");
}

}  // namespace
}  // namespace ss
