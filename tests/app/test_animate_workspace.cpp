// The Animate workspace without a window: bake the demo under a preset as a job, play it back
// at display rate, rebuild frames beyond the memory budget from their guides, notice a changed
// hairstyle, import pose tracks (bad ones reported) and export the baked frames.
#include <gtest/gtest.h>

#include <fstream>

#include "app/studio.hpp"
#include "app/workspaces/animate_workspace.hpp"
#include "core/anim/pose_track_io.hpp"
#include "core/io/strand_file.hpp"
#include "render/offscreen/offscreen_context.hpp"
#include "support/test_paths.hpp"

namespace fs = std::filesystem;

namespace ss {
namespace {

constexpr std::size_t kFrames = 16;

class AnimateWorkspaceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    context_ = create_offscreen_context(64, 64);
    engine_ = create_gl_engine(fs::path(SS_SOURCE_DIR) / "resources" / "shaders");
    studio_ = std::make_unique<Studio>(*engine_, StudioOptions{});
    studio_->load_demo_now("straight");
    studio_->set_workspace(Workspace::Animate);
    AnimateViewState& st = studio_->module<AnimateWorkspace>().state();
    st.preset = anim::motion_preset_params(anim::MotionPreset::Shake);
    st.preset.frames = kFrames;
    st.options.guide_count = 200;
  }
  void TearDown() override {
    studio_.reset();
    engine_.reset();
    context_.reset();
  }
  void settle() {
    while (!studio_->jobs().idle() || studio_->module<AnimateWorkspace>().busy()) {
      studio_->jobs().wait_all();
      studio_->tick(0.0, false);
    }
    studio_->tick(0.0, false);
  }
  std::shared_ptr<const AnimationCache> bake() {
    studio_->module<AnimateWorkspace>().bake_animation();
    EXPECT_TRUE(studio_->module<AnimateWorkspace>().state().baking);
    settle();
    return studio_->module<AnimateWorkspace>().state().cache;
  }
  std::shared_ptr<const StrandSetData> shown() {
    const auto& display = studio_->module<AnimateWorkspace>().state().display;
    if (!display) return nullptr;
    return display->find(studio_->module<AnimateWorkspace>().state().cache->hair_node)
        ->as<StrandSetData>();
  }
  std::unique_ptr<OffscreenContext> context_;
  std::unique_ptr<RenderEngine> engine_;
  std::unique_ptr<Studio> studio_;
};

TEST_F(AnimateWorkspaceTest, BakeHoldsEveryFrameWithRootsOnTheMovingScalp) {
  const auto cache = bake();
  ASSERT_TRUE(cache);
  ASSERT_EQ(cache->frame_count(), kFrames);
  EXPECT_EQ(cache->cached_frames, kFrames);
  EXPECT_FALSE(cache->follower);  // nothing to rebuild
  EXPECT_LT(cache->measures.max_segment_length_error, 1e-3);
  EXPECT_EQ(cache->measures.max_root_error_m, 0.0);
  EXPECT_EQ(cache->guide_offsets.size(), 201u);

  // The displayed frame is the baked one, the head moved by the frame's pose, the rest untouched.
  studio_->module<AnimateWorkspace>().show_animation_frame(5.7);
  EXPECT_EQ(studio_->module<AnimateWorkspace>().state().shown_frame, 5);
  ASSERT_EQ(shown(), cache->frames[5]);
  const Scene& display = *studio_->module<AnimateWorkspace>().state().display;
  ASSERT_FALSE(cache->head_meshes.empty());
  const NodeId head = cache->head_meshes.front();
  const Transform moved = display.find(head)->local;
  const anim::RigidPose& pose = cache->poses[5];
  EXPECT_GT(pose.rotation.angularDistance(Eigen::Quaternionf::Identity()), 0.05f);
  EXPECT_TRUE(moved.rotation.isApprox(pose.rotation * studio_->scene().find(head)->local.rotation));
  const auto rest = studio_->scene().find(cache->hair_node)->as<StrandSetData>();
  EXPECT_EQ(rest, cache->rest);  // the scene keeps the rest groom
  const StrandSetData& frame = *cache->frames[5];
  for (std::size_t s = 0; s < frame.strand_count(); s += 97)
    EXPECT_LT((frame.root(s) - pose.apply(rest->root(s))).norm(), 1e-6f);
}

TEST_F(AnimateWorkspaceTest, FramesBeyondTheBudgetAreRebuiltFromTheirGuides) {
  const auto full = bake();
  ASSERT_TRUE(full);
  studio_->module<AnimateWorkspace>().state().budget_mib =
      16;  // one frame of 10k x 100 points (about 12 MiB)
  const auto small = bake();
  ASSERT_TRUE(small);
  EXPECT_LT(small->cached_frames, kFrames);
  EXPECT_LE(small->cached_bytes, small->budget_bytes);
  ASSERT_TRUE(small->follower);
  EXPECT_FALSE(small->frames[kFrames - 1]);
  studio_->module<AnimateWorkspace>().show_animation_frame(kFrames - 1);
  const auto rebuilt = shown();
  ASSERT_TRUE(rebuilt);
  const StrandSetData& expected = *full->frames[kFrames - 1];
  ASSERT_EQ(rebuilt->positions.rows(), expected.positions.rows());
  EXPECT_LT((rebuilt->positions - expected.positions).cwiseAbs().maxCoeff(), 1e-5f);
}

TEST_F(AnimateWorkspaceTest, PlaybackFollowsTheClockAndLoops) {
  ASSERT_TRUE(bake());
  AnimateViewState& st = studio_->module<AnimateWorkspace>().state();
  st.frame = 0;
  st.playing = true;
  st.loop = true;
  EXPECT_TRUE(studio_->wants_continuous_frames());
  studio_->tick(100.0, false);
  studio_->tick(100.2, false);  // 0.2 s at 30 fps
  EXPECT_NEAR(st.frame, 6.0, 1e-6);
  EXPECT_EQ(st.shown_frame, 6);
  studio_->tick(100.4, false);
  studio_->tick(100.6, false);  // frame 18 of 16: wraps to 2
  EXPECT_NEAR(st.frame, 2.0, 1e-6);
  st.loop = false;
  studio_->tick(100.85, false);
  studio_->tick(101.1, false);
  EXPECT_FALSE(st.playing);
  EXPECT_EQ(st.shown_frame, static_cast<int>(kFrames) - 1);
  // Leaving the workspace drops the animated picture: the other workspaces show the scene.
  studio_->set_workspace(Workspace::Groom);
  studio_->tick(101.2, false);
  EXPECT_FALSE(st.display);
}

TEST_F(AnimateWorkspaceTest, AChangedHairstyleMakesTheBakeStale) {
  const auto cache = bake();
  ASSERT_TRUE(cache);
  studio_->module<AnimateWorkspace>().show_animation_frame(3);
  ASSERT_TRUE(studio_->module<AnimateWorkspace>().state().display);
  auto edited = std::make_shared<StrandSetData>(*cache->rest);
  edited->positions.array() += 0.001f;
  studio_->undo().begin("Move hair");
  studio_->scene().set_payload(cache->hair_node, std::shared_ptr<const StrandSetData>(edited));
  studio_->undo().commit();
  studio_->tick(0.0, false);
  EXPECT_TRUE(studio_->module<AnimateWorkspace>().state().stale);
  EXPECT_FALSE(studio_->module<AnimateWorkspace>().state().display);
  studio_->undo().undo();
  studio_->tick(0.0, false);
  EXPECT_FALSE(studio_->module<AnimateWorkspace>().state().stale);
  EXPECT_TRUE(studio_->module<AnimateWorkspace>().state().display);
}

TEST_F(AnimateWorkspaceTest, ImportedTracksDriveTheBakeAndBadOnesAreReported) {
  const fs::path dir = test::output_dir("animate_workspace");
  PoseTrackData track = anim::make_motion_track(studio_->module<AnimateWorkspace>().state().preset);
  track.rotations.resize(9);
  track.translations.resize(9);
  anim::write_pose_track(dir / "nine.json", track);
  const std::size_t nodes = studio_->scene().size();
  studio_->module<AnimateWorkspace>().import_pose_track(dir / "nine.json");
  EXPECT_EQ(studio_->scene().size(), nodes + 1);
  EXPECT_TRUE(studio_->module<AnimateWorkspace>().state().use_scene_track);
  const auto cache = bake();
  ASSERT_TRUE(cache);
  EXPECT_EQ(cache->frame_count(), 9u);

  {
    std::ofstream bad(dir / "bad.csv");
    bad << "frame,qw,qx,qy,qz,tx,ty,tz\n0,1,0,0,0,0,0,0\n1,nan,0,0,0,0,0,0\n";
  }
  const std::size_t messages = studio_->messages().size();
  studio_->module<AnimateWorkspace>().import_pose_track(dir / "bad.csv");
  EXPECT_EQ(studio_->scene().size(), nodes + 1);
  ASSERT_GT(studio_->messages().size(), messages);
  EXPECT_EQ(studio_->messages().back().level, Message::Error);
  EXPECT_NE(studio_->messages().back().text.find("bad.csv"), std::string::npos)
      << studio_->messages().back().text;
}

TEST_F(AnimateWorkspaceTest, ExportWritesEveryBakedFrame) {
  studio_->module<AnimateWorkspace>().state().budget_mib = 16;  // exports rebuilt frames too
  const auto cache = bake();
  ASSERT_TRUE(cache);
  const fs::path out = test::output_dir("animate_workspace") / "frames";
  fs::remove_all(out);
  studio_->module<AnimateWorkspace>().export_animation(out, "hair");
  EXPECT_TRUE(studio_->module<AnimateWorkspace>().state().exporting);
  settle();
  EXPECT_FALSE(studio_->module<AnimateWorkspace>().state().exporting);
  StrandImportOptions as_stored;
  as_stored.scale = 1.f;
  as_stored.up = 'y';
  for (std::size_t f : {std::size_t{0}, kFrames - 1}) {
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%04zu.hair", f);
    ASSERT_TRUE(fs::exists(out / name)) << name;
    const StrandSetData read = read_strands(out / name, as_stored);
    studio_->module<AnimateWorkspace>().show_animation_frame(static_cast<double>(f));
    const auto expected = shown();
    ASSERT_EQ(read.positions.rows(), expected->positions.rows());
    EXPECT_LT((read.positions - expected->positions).cwiseAbs().maxCoeff(), 1e-6f);
  }
  EXPECT_FALSE(fs::exists(out / "frame_0016.hair"));
  const fs::path glb = test::output_dir("animate_workspace") / "baked.glb";
  studio_->module<AnimateWorkspace>().export_animation(glb, "scene");
  settle();
  EXPECT_TRUE(fs::exists(glb));
  EXPECT_GT(fs::file_size(glb), 100000u);
  EXPECT_NE(studio_->messages().back().text.find("16 animated frames"), std::string::npos)
      << studio_->messages().back().text;
  const fs::path usda = test::output_dir("animate_workspace") / "baked.usda";
  studio_->module<AnimateWorkspace>().export_animation(usda, "scene");
  settle();
  EXPECT_NE(studio_->messages().back().text.find("16 animated frames"), std::string::npos)
      << studio_->messages().back().text;
  std::ifstream layer(usda);
  const std::string text((std::istreambuf_iterator<char>(layer)), {});
  EXPECT_NE(text.find("timeCodesPerSecond"), std::string::npos);
  EXPECT_NE(text.find("points.timeSamples"), std::string::npos);
  studio_->module<AnimateWorkspace>().export_animation(out, "fbx");
  EXPECT_EQ(studio_->messages().back().level, Message::Error);
}

TEST_F(AnimateWorkspaceTest, TrainsTheInertialModelAndBakesWithIt) {
  AnimateViewState& st = studio_->module<AnimateWorkspace>().state();
  dynamics::InertialTrainOptions& t = st.train_options;
  t.hidden = {16};
  t.epochs = 2;
  t.batches_per_epoch = 20;
  t.training_guides = 24;
  t.timing_frames = 0;
  studio_->module<AnimateWorkspace>().train_inertial_model();
  EXPECT_TRUE(st.training);
  settle();
  EXPECT_FALSE(st.training);
  ASSERT_TRUE(st.model);
  ASSERT_TRUE(st.model_report);
  EXPECT_GT(st.model_report->held_out.frames, 0u);
  EXPECT_EQ(st.options.driver, dynamics::GuideDriver::Learned);
  const auto cache = bake();
  ASSERT_TRUE(cache);
  EXPECT_EQ(cache->measures.max_root_error_m, 0.0);
  EXPECT_LT(cache->measures.max_segment_length_error, 1e-3);
  // Saved and loaded back, the model is the same network.
  const fs::path file = test::output_dir("animate_workspace") / "model.ssnn";
  studio_->module<AnimateWorkspace>().save_inertial_model(file);
  const auto trained = st.model;
  studio_->module<AnimateWorkspace>().load_inertial_model(file);
  ASSERT_NE(st.model, trained);
  EXPECT_EQ(st.model->parameter_count(), trained->parameter_count());
  std::ofstream(file, std::ios::trunc) << "not a model";
  studio_->module<AnimateWorkspace>().load_inertial_model(file);
  EXPECT_EQ(studio_->messages().back().level, Message::Error);
  EXPECT_NE(studio_->messages().back().text.find("model.ssnn"), std::string::npos);
}

}  // namespace
}  // namespace ss
