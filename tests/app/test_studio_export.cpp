// File > Export: the studio writes the scene it shows through export_scene, as a job, for the
// chosen preset, and says what it wrote (or why it could not) in the status bar.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include "app/studio.hpp"
#include "core/io/export_options.hpp"
#include "support/fake_engine.hpp"
#include "support/gltf_read.hpp"
#include "support/test_paths.hpp"

namespace ss {
namespace {

namespace fs = std::filesystem;

void finish_jobs(Studio& studio) {
  for (int i = 0; i < 4; ++i) {
    studio.jobs().wait_all();
    studio.tick(0.0, false);
  }
}

bool said(const Studio& studio, Message::Level level, const std::string& part) {
  for (const Message& m : studio.messages())
    if (m.level == level && m.text.find(part) != std::string::npos) return true;
  return false;
}

TEST(StudioExport, WritesTheVisibleSceneForThePreset) {
  test::FakeEngine engine;
  Studio studio(engine, {});
  studio.load_demo_now("straight");
  NodeId hair = 0;
  for (NodeId id : studio.scene().order())
    if (studio.scene().find(id)->name == "Hair") hair = id;
  ASSERT_NE(hair, 0u);
  studio.scene().set_visible(hair, false);
  const fs::path path = test::output_dir("studio_export") / "scene.glb";
  fs::remove(path);
  studio.export_scene(path, *find_export_preset("unreal"));
  finish_jobs(studio);
  ASSERT_TRUE(said(studio, Message::Info, "Exported " + path.string())) << path;
  const tinygltf::Model model = test::load_glb(path);
  EXPECT_EQ(model.asset.extras.Get("preset").Get<std::string>(), "unreal");
  for (const auto& node : model.nodes) EXPECT_NE(node.name, "Hair");
}

TEST(StudioExport, AFailedExportSaysWhy) {
  test::FakeEngine engine;
  Studio studio(engine, {});
  const fs::path path = test::output_dir("studio_export") / "empty.glb";
  studio.export_scene(path, export_presets().front());
  finish_jobs(studio);
  EXPECT_TRUE(said(studio, Message::Error, "nothing to export"));
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace ss
