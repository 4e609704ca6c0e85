// The Fit workspace without a window: fit a small synthetic capture as a job, watch the loss
// and the P/R/F table grow, pause and resume between iterations, cancel quickly, and keep the
// result as one undo step with the initialisation a toggle away.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "app/studio.hpp"
#include "app/workspaces/capture_workspace.hpp"
#include "app/workspaces/fit_workspace.hpp"
#include "core/synthetic/synth_capture.hpp"
#include "render/offscreen/offscreen_context.hpp"
#include "support/test_paths.hpp"

namespace fs = std::filesystem;

namespace ss {
namespace {

using Clock = std::chrono::steady_clock;

const fs::path& small_capture() {
  static const fs::path dir = [] {
    const auto d = test::own_output_dir("fit_workspace") / "capture";
    fs::remove_all(d);
    synthetic::SynthCaptureOptions options;
    options.out = d;
    options.views = 8;
    options.width = options.height = 128;
    options.strands = 1500;
    synthetic::write_synthetic_capture(options);
    return d;
  }();
  return dir;
}

class FitWorkspaceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    context_ = create_offscreen_context(64, 64);
    engine_ = create_gl_engine(fs::path(SS_SOURCE_DIR) / "resources" / "shaders");
    studio_ = std::make_unique<Studio>(*engine_, StudioOptions{});
    std::string error;
    ASSERT_TRUE(studio_->open_capture_now(small_capture(), &error)) << error;
    studio_->set_workspace(Workspace::Fit);
    FitViewState& fit = studio_->module<FitWorkspace>().state();
    fit.job.init_options.strands = 300;
    fit.job.solver.iterations = 12;
    fit.job.solver.snapshot_every = 3;
  }
  void TearDown() override {
    studio_.reset();
    engine_.reset();
    context_.reset();
  }
  void settle() {
    while (!studio_->jobs().idle() || studio_->module<FitWorkspace>().busy()) {
      studio_->jobs().wait_all();
      studio_->tick(0.0, false);
    }
    studio_->tick(0.0, false);
  }
  // Ticks until `done` or 60 s.
  template <class Done>
  bool tick_until(const Done& done) {
    const auto start = Clock::now();
    while (!done()) {
      studio_->tick(0.0, false);
      if (Clock::now() - start > std::chrono::seconds(60)) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    studio_->tick(0.0, false);
    return true;
  }
  std::unique_ptr<OffscreenContext> context_;
  std::unique_ptr<RenderEngine> engine_;
  std::unique_ptr<Studio> studio_;
};

TEST_F(FitWorkspaceTest, RunsToTheEndAsOneUndoStepWithLossAndMetrics) {
  studio_->module<FitWorkspace>().start_fit();
  ASSERT_TRUE(studio_->module<FitWorkspace>().busy());
  settle();
  const FitViewState& fit = studio_->module<FitWorkspace>().state();
  ASSERT_TRUE(fit.run);
  {
    std::lock_guard<std::mutex> lock(fit.run->mutex);
    EXPECT_EQ(fit.run->history.size(), 12u);
    EXPECT_EQ(fit.run->seconds.size(), 12u);
    EXPECT_LT(fit.run->history.back().total, fit.run->history.front().total);
    // Snapshots at 0 (the initialisation), 3, 6, 9, 12, and the final result.
    ASSERT_GE(fit.run->prf.size(), 5u);
    EXPECT_EQ(fit.run->prf.front().first, 0);
    EXPECT_EQ(fit.run->prf.back().first, 12);
    EXPECT_EQ(fit.run->prf.back().second.size(), 3u);
    EXPECT_FALSE(fit.run->error_image.pixels.empty());
    EXPECT_EQ(fit.run->error_image.width, 128);
  }
  EXPECT_TRUE(fit.has_ground_truth);
  ASSERT_TRUE(studio_->scene().contains(fit.fit_node));
  const auto result = studio_->scene().find(fit.fit_node)->as<StrandSetData>();
  ASSERT_TRUE(result);
  EXPECT_EQ(result->strand_count(), 300u);
  EXPECT_NE(result, fit.initial);
  // Before / after.
  studio_->module<FitWorkspace>().state().show_before = true;
  studio_->tick(0.0, false);
  EXPECT_EQ(studio_->scene().find(fit.fit_node)->as<StrandSetData>(), fit.initial);
  studio_->module<FitWorkspace>().state().show_before = false;
  studio_->tick(0.0, false);
  EXPECT_EQ(studio_->scene().find(fit.fit_node)->as<StrandSetData>(), result);
  // Undo takes the fit back to where it started, then removes the Fit node.
  EXPECT_EQ(studio_->undo().undo_label(), "Fit strands");
  studio_->undo().undo();
  EXPECT_EQ(studio_->scene().find(fit.fit_node)->as<StrandSetData>(), fit.initial);
  studio_->undo().undo();
  EXPECT_FALSE(studio_->scene().contains(fit.fit_node));
}

TEST_F(FitWorkspaceTest, PausesBetweenIterationsAndCancelsQuickly) {
  studio_->module<FitWorkspace>().state().job.solver.iterations = 400;
  studio_->module<FitWorkspace>().start_fit();
  FitRun& run = *studio_->module<FitWorkspace>().state().run;
  run.pause_at = 4;
  ASSERT_TRUE(tick_until([&] { return run.at_pause.load(); }));
  std::size_t done = 0;
  {
    std::lock_guard<std::mutex> lock(run.mutex);
    done = run.history.size();
  }
  EXPECT_EQ(done, 4u);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  {
    std::lock_guard<std::mutex> lock(run.mutex);
    EXPECT_EQ(run.history.size(), done);  // paused means paused
  }
  studio_->module<FitWorkspace>().set_fit_paused(false);
  ASSERT_TRUE(tick_until([&] {
    std::lock_guard<std::mutex> lock(run.mutex);
    return run.history.size() >= done + 3;
  }));
  const auto start = Clock::now();
  studio_->module<FitWorkspace>().cancel_fit();
  studio_->jobs().wait_all();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 0.5);
  studio_->tick(0.0, false);
  EXPECT_FALSE(studio_->module<FitWorkspace>().busy());
  // The strands stay at the last snapshot, as one undo step.
  EXPECT_EQ(studio_->undo().undo_label(), "Fit strands");
}

TEST_F(FitWorkspaceTest, FindHeadAddsTheCapturesHeadAndAlignReplacesAMeshAsOneUndoStepEach) {
  FitWorkspace& fit = studio_->module<FitWorkspace>();
  Scene& scene = studio_->scene();
  const std::size_t nodes = scene.size();
  fit.find_head();
  settle();
  ASSERT_NE(fit.state().head_node, 0u);
  EXPECT_EQ(scene.size(), nodes + 1);
  const auto head = scene.find(fit.state().head_node)->as<MeshData>();
  EXPECT_GT(head->count_label(RegionLabel::Scalp), 100u);
  EXPECT_EQ(studio_->undo().undo_label(), "Find head");
  // The found head, moved away, is aligned back in place of its payload.
  Transform moved;
  moved.translation = Eigen::Vector3f(0.03f, 0.02f, -0.02f);
  scene.set_transform(fit.state().head_node, moved);
  fit.find_head();
  settle();
  EXPECT_EQ(studio_->undo().undo_label(), "Align head to capture");
  EXPECT_EQ(scene.size(), nodes + 1);
  EXPECT_TRUE(scene.find(fit.state().head_node)->local == Transform{});
  const auto aligned = scene.find(fit.state().head_node)->as<MeshData>();
  const auto& a = aligned->mesh.point(TriMesh::VertexHandle(0));
  const auto& b = head->mesh.point(TriMesh::VertexHandle(0));
  EXPECT_LT((a - b).norm(), 0.005f);
  // The fit roots its strands on the chosen head.
  EXPECT_EQ(fit.job_options().head_mesh_data, aligned);
  studio_->undo().undo();
  EXPECT_TRUE(scene.find(fit.state().head_node)->local == moved);
}

TEST_F(FitWorkspaceTest, TheCaptureWorkspaceFindsTheHeadTheFitUses) {
  studio_->set_workspace(Workspace::Capture);
  studio_->module<CaptureWorkspace>().find_head();
  settle();
  const NodeId head = studio_->module<FitWorkspace>().state().head_node;
  ASSERT_NE(head, 0u);
  EXPECT_EQ(studio_->scene().find(head)->name, "Head (capture)");
  EXPECT_EQ(studio_->undo().undo_label(), "Find head");
}

TEST_F(FitWorkspaceTest, ScoresComparedSetsSideBySideInTheirOwnColours) {
  FitWorkspace& fit = studio_->module<FitWorkspace>();
  Scene& scene = studio_->scene();
  const NodeId truth = scene.nodes_of_kind(NodeKind::StrandSet).front();
  // A second set: the truth shifted by 1 cm, as another tool's poorer fit.
  auto shifted = std::make_shared<StrandSetData>(*scene.find(truth)->as<StrandSetData>());
  shifted->positions.col(0).array() += 0.01f;
  const NodeId other = scene.add("Other fit", std::shared_ptr<const StrandSetData>(shifted));
  fit.state().compared = {truth, other};
  fit.score_sets();
  settle();
  const std::vector<FitSetScore>& scores = fit.state().scores;
  ASSERT_EQ(scores.size(), 2u);
  ASSERT_EQ(scores[0].score.prf.size(), 3u);
  EXPECT_NEAR(scores[0].score.prf[1].f, 1.0, 1e-9);  // the truth against itself
  EXPECT_LT(scores[1].score.prf[0].f, scores[0].score.prf[0].f);
  EXPECT_FALSE(scores[1].score.error_image.pixels.empty());
  // Colour by set: the viewport shows each compared set in its colour.
  ASSERT_NE(fit.display_scene(), nullptr);
  const auto drawn = fit.display_scene()->find(other)->as<StrandSetData>();
  ASSERT_EQ(drawn->colors.rows(), drawn->positions.rows());
  EXPECT_TRUE(drawn->colors.row(0).transpose().isApprox(compared_set_color(1)));
  ViewSettings settings;
  settings.strand_color = StrandColorMode::Direction;
  fit.adjust_view_settings(settings);
  EXPECT_EQ(settings.strand_color, StrandColorMode::Stored);
}

TEST(FitWorkspaceWithoutCapture, SaysWhatIsMissing) {
  auto context = create_offscreen_context(64, 64);
  auto engine = create_gl_engine(fs::path(SS_SOURCE_DIR) / "resources" / "shaders");
  Studio studio(*engine, {});
  studio.load_demo_now("straight");
  studio.module<FitWorkspace>().start_fit();
  EXPECT_FALSE(studio.module<FitWorkspace>().busy());
  ASSERT_FALSE(studio.messages().empty());
  EXPECT_NE(studio.messages().back().text.find("capture"), std::string::npos);
}

}  // namespace
}  // namespace ss
