// The studio's commands, jobs and autosave, driven without a window.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "app/resources.hpp"
#include "app/studio.hpp"
#include "app/workspaces/groom_workspace.hpp"
#include "core/io/autosave_store.hpp"
#include "core/io/project_file.hpp"
#include "render/offscreen/offscreen_context.hpp"
#include "support/synthetic_capture.hpp"
#include "support/test_paths.hpp"

#include <fstream>

namespace ss {
namespace {

class StudioTest : public ::testing::Test {
 protected:
  void SetUp() override {
    context_ = create_offscreen_context(64, 64);
    engine_ = create_gl_engine(std::filesystem::path(SS_SOURCE_DIR) / "resources" / "shaders");
  }
  void TearDown() override {
    engine_.reset();
    context_.reset();
  }
  void finish_jobs(Studio& studio) {
    studio.jobs().wait_all();
    studio.tick(0.0, false);
  }
  std::unique_ptr<OffscreenContext> context_;
  std::unique_ptr<RenderEngine> engine_;
};

TEST_F(StudioTest, DemoLoadsAndFrames) {
  Studio studio(*engine_, {});
  studio.load_demo_now("curly");
  EXPECT_NE(studio.scene().first_of_kind(NodeKind::Mesh), nullptr);
  EXPECT_NE(studio.scene().first_of_kind(NodeKind::StrandSet), nullptr);
  EXPECT_NE(studio.scene().first_of_kind(NodeKind::CameraRig), nullptr);
  EXPECT_GT(studio.viewport().orbit.distance, 0.1f);
  EXPECT_FALSE(studio.undo().dirty());
  EXPECT_THROW(studio.load_demo_now("bald"), std::invalid_argument);
  EXPECT_NE(studio.scene().first_of_kind(NodeKind::StrandSet), nullptr);  // unchanged
}

TEST_F(StudioTest, DeleteSelectionIsOneUndoStep) {
  Studio studio(*engine_, {});
  studio.load_demo_now("straight");
  const std::size_t before = studio.scene().size();
  const NodeId hair = studio.scene().first_of_kind(NodeKind::StrandSet)->id;
  studio.scene().select_only(hair);
  studio.delete_selection();
  EXPECT_EQ(studio.scene().size(), before - 1);
  EXPECT_TRUE(studio.undo().dirty());
  studio.undo().undo();  // the delete
  EXPECT_EQ(studio.scene().size(), before);
  EXPECT_TRUE(studio.scene().contains(hair));
}

TEST_F(StudioTest, SaveRunsAsAJobAndReopens) {
  const auto dir = test::output_dir("studio_save");
  const auto path = dir / "demo.ssproj";
  std::filesystem::remove(path);
  Studio studio(*engine_, {});
  studio.load_demo_now("wavy");
  studio.scene().set_name(studio.scene().first_of_kind(NodeKind::Mesh)->id, "Bust");
  EXPECT_TRUE(studio.undo().dirty());
  studio.save_project(path);
  finish_jobs(studio);
  EXPECT_FALSE(studio.undo().dirty());
  EXPECT_EQ(studio.project_path(), path);

  Studio other(*engine_, {});
  std::string error;
  ASSERT_TRUE(other.open_project_now(path, &error)) << error;
  EXPECT_EQ(other.scene().size(), studio.scene().size());
  EXPECT_EQ(other.scene().first_of_kind(NodeKind::Mesh)->name, "Bust");
  EXPECT_FALSE(other.open_project_now(dir / "missing.ssproj", &error));
  EXPECT_NE(error.find("missing.ssproj"), std::string::npos);
  EXPECT_EQ(other.scene().first_of_kind(NodeKind::Mesh)->name, "Bust");  // unchanged
}

TEST_F(StudioTest, AutosavesWhenIdleAndOffersRestoreAfterACrash) {
  const auto dir = test::output_dir("studio_autosave") / "state";
  std::filesystem::remove_all(dir);
  // A session that crashes: autosaves an edited demo, then dies without ending its session.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    Scene scene;
    scene.add("Crashed work", std::make_shared<StrandSetData>(StrandSetData::uniform(3, 4)));
    AutosaveStore store(dir);
    store.begin_session();
    store.save(scene, nlohmann::json::object());
    _exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);

  StudioOptions options;
  options.autosave_dir = dir;
  Studio studio(*engine_, options);
  ASSERT_TRUE(studio.restore_offered());
  std::string error;
  ASSERT_TRUE(studio.restore_autosave(&error)) << error;
  EXPECT_FALSE(studio.restore_offered());
  ASSERT_NE(studio.scene().first_of_kind(NodeKind::StrandSet), nullptr);
  EXPECT_EQ(studio.scene().first_of_kind(NodeKind::StrandSet)->name, "Crashed work");
  EXPECT_TRUE(studio.undo().dirty());  // restored work is not saved anywhere yet

  // An edit, then idle time: the studio autosaves it.
  studio.scene().set_name(studio.scene().first_of_kind(NodeKind::StrandSet)->id, "Edited");
  studio.tick(1000.0, true);   // input just now: too early
  studio.tick(1003.0, false);  // idle long enough
  finish_jobs(studio);
  Scene autosaved;
  load_project(AutosaveStore(dir).autosave_path(), autosaved);
  ASSERT_NE(autosaved.first_of_kind(NodeKind::StrandSet), nullptr);
  EXPECT_EQ(autosaved.first_of_kind(NodeKind::StrandSet)->name, "Edited");
  studio.shutdown(800, 600);
  EXPECT_FALSE(std::filesystem::exists(AutosaveStore(dir).autosave_path()));
}

}  // namespace
}  // namespace ss

namespace ss {
namespace {

TEST_F(StudioTest, GroomOptionsAndFibresTravelWithTheProject) {
  const auto path = test::output_dir("studio_groom") / "groom.ssproj";
  std::filesystem::remove(path);
  Studio studio(*engine_, {});
  studio.load_demo_now("straight");
  studio.module<GroomWorkspace>().state().fibre_count = 2000;
  studio.module<GroomWorkspace>().state().fibres.clump = 0.4f;
  studio.module<GroomWorkspace>().state().binding.weighting = groom::FibreWeighting::Barycentric;
  studio.module<GroomWorkspace>().generate_fibres();
  studio.tick(0.0, false);
  EXPECT_TRUE(studio.module<GroomWorkspace>().busy());
  finish_jobs(studio);
  const Node* fibres = studio.scene().find(studio.module<GroomWorkspace>().state().fibres_node);
  ASSERT_NE(fibres, nullptr);
  EXPECT_EQ(fibres->as<StrandSetData>()->strand_count(), 2000u);
  EXPECT_EQ(studio.undo().undo_label(), "Generate fibres");  // regrowing is not a step
  studio.save_project(path);
  finish_jobs(studio);

  Studio other(*engine_, {});
  std::string error;
  ASSERT_TRUE(other.open_project_now(path, &error)) << error;
  EXPECT_EQ(other.module<GroomWorkspace>().state().fibre_count, 2000);
  EXPECT_FLOAT_EQ(other.module<GroomWorkspace>().state().fibres.clump, 0.4f);
  EXPECT_EQ(other.module<GroomWorkspace>().state().binding.weighting,
            groom::FibreWeighting::Barycentric);
  // The reopened fibres are adopted and regrown from the same guides and options.
  other.tick(0.0, false);
  finish_jobs(other);
  const Node* again = other.scene().find(other.module<GroomWorkspace>().state().fibres_node);
  ASSERT_NE(again, nullptr);
  EXPECT_EQ(again->name, "Fibres");
  EXPECT_EQ(again->as<StrandSetData>()->positions, fibres->as<StrandSetData>()->positions);
}

// SIGTERM, SIGHUP or SIGINT: the quit path without a user to ask. Unsaved work is autosaved and
// kept, the lock released, and the next start offers the work for restore.
TEST_F(StudioTest, QuitOnSignalKeepsUnsavedWorkForTheNextStart) {
  const auto dir = test::output_dir("studio_signal") / "state";
  std::filesystem::remove_all(dir);
  {
    StudioOptions options;
    options.autosave_dir = dir;
    Studio studio(*engine_, options);
    studio.load_demo_now("straight");
    studio.scene().set_name(studio.scene().first_of_kind(NodeKind::StrandSet)->id, "Unsaved");
    const std::string said = studio.quit_on_signal("SIGTERM");
    EXPECT_EQ(said, "stopped by SIGTERM; unsaved changes autosaved to " +
                        AutosaveStore(dir).autosave_path().string() +
                        ", offered for restore on the next start");
    EXPECT_TRUE(studio.quit_requested());
    studio.shutdown(800, 600);
  }
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().extension(), ".ssproj") << "left behind: " << entry.path();
  StudioOptions options;
  options.autosave_dir = dir;
  Studio next(*engine_, options);
  ASSERT_TRUE(next.restore_offered());
  std::string error;
  ASSERT_TRUE(next.restore_autosave(&error)) << error;
  EXPECT_EQ(next.scene().first_of_kind(NodeKind::StrandSet)->name, "Unsaved");
  next.shutdown(800, 600);

  // Nothing unsaved: a plain quit, nothing kept.
  Studio clean(*engine_, options);
  clean.load_demo_now("straight");
  EXPECT_EQ(clean.quit_on_signal("SIGHUP"), "stopped by SIGHUP; nothing unsaved");
  clean.shutdown(800, 600);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

// A capture file that cannot be read is named in the status bar, with the layer it leaves out.
TEST_F(StudioTest, CaptureProblemIsShownInTheStatusBar) {
  const auto capture = test::write_test_capture(
      test::output_dir("studio_capture_problem") / "capture", 2, 32, 32, 50);
  const auto mask = capture / "masks" / "hair" / "view_000.png";
  std::ofstream(mask, std::ios::binary | std::ios::trunc) << "\x89PNG\r\n\x1a\n";  // cut short
  Studio studio(*engine_, {});
  std::string error;
  ASSERT_TRUE(studio.open_capture_now(capture, &error)) << error;
  ASSERT_FALSE(studio.messages().empty());
  const Message& m = studio.messages().back();
  EXPECT_EQ(m.level, Message::Warning);
  EXPECT_EQ(m.text, "Opened capture capture: " + mask.string() +
                        "@8: truncated PNG (chunk header cut off) (hair mask of camera "
                        "'view_000.png' left out)");
}

}  // namespace
}  // namespace ss
