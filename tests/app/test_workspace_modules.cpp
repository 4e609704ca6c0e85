// The workspace modules against a fake engine (no OpenGL): the registry's one table, every
// workspace forgetting the old scene's nodes on New and Open, the shortcut tables read by both
// the help overlay and the key handling, and saved workspace states that are missing, old or
// malformed.
#include <gtest/gtest.h>

#include <imgui.h>

#include "app/gui_frame.hpp"
#include "app/studio.hpp"
#include "app/workspace_registry.hpp"
#include "app/workspaces/animate_workspace.hpp"
#include "app/workspaces/capture_workspace.hpp"
#include "app/workspaces/fit_workspace.hpp"
#include "app/workspaces/groom_workspace.hpp"
#include "app/workspaces/scan_workspace.hpp"
#include "core/io/project_file.hpp"
#include "core/scan/tof_capture_io.hpp"
#include "core/scan/tof_simulator.hpp"
#include "panels/panels.hpp"
#include "support/fake_engine.hpp"
#include "support/test_paths.hpp"

namespace fs = std::filesystem;

namespace ss {
namespace {

TEST(WorkspaceRegistry, OneTableGivesOrderNamesAndKeys) {
  const std::vector<Workspace> order = all_workspaces();
  const std::vector<Workspace> expected = {Workspace::Capture, Workspace::Scan, Workspace::Groom,
                                           Workspace::Fit, Workspace::Animate};
  EXPECT_EQ(order, expected);
  EXPECT_EQ(workspace_key_list(), "capture, scan, groom, fit or animate");
  for (Workspace w : order) {
    Workspace parsed;
    ASSERT_TRUE(parse_workspace(workspace_id(w), &parsed));
    EXPECT_EQ(parsed, w);
  }
  test::FakeEngine engine;
  Studio studio(engine, StudioOptions{});
  ASSERT_EQ(studio.workspaces().size(), order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    EXPECT_EQ(studio.workspaces()[i]->info().id, order[i]);
    EXPECT_STREQ(studio.workspaces()[i]->info().name, workspace_name(order[i]));
  }
}

fs::path small_tof_capture() {
  const auto d = test::own_output_dir("workspace_modules") / "tof";
  fs::remove_all(d);
  scan::TofSimOptions o;
  o.views = 4;
  o.frames = 4;
  o.strands = 800;
  scan::write_tof_capture(scan::simulate_tof_capture(o), d);
  return d;
}

class WorkspaceModulesTest : public ::testing::Test {
 protected:
  void SetUp() override { studio_ = std::make_unique<Studio>(engine_, StudioOptions{}); }
  void settle() {
    while (!studio_->jobs().idle() || studio_->workspaces_busy()) {
      studio_->jobs().wait_all();
      studio_->tick(0.0, false);
    }
    studio_->tick(0.0, false);
  }
  std::string last_message() const {
    return studio_->messages().empty() ? "" : studio_->messages().back().text;
  }
  bool said(const std::string& text) const {
    for (const Message& m : studio_->messages())
      if (m.text.find(text) != std::string::npos) return true;
    return false;
  }
  // Fibres, a short bake and a scan: three workspaces hold node ids of this scene.
  void fill_workspaces() {
    studio_->load_demo_now("straight");
    GroomWorkspace& groom = studio_->module<GroomWorkspace>();
    groom.state().fibre_count = 500;
    groom.generate_fibres();
    settle();
    AnimateWorkspace& animate = studio_->module<AnimateWorkspace>();
    animate.state().preset.frames = 4;
    animate.state().options.guide_count = 40;
    animate.bake_animation();
    settle();
    ScanWorkspace& scan = studio_->module<ScanWorkspace>();
    scan.open_scan_capture(small_tof_capture());
    scan.state().options.max_refine_iterations = 1;
    scan.state().options.poisson_depth = 6;
    scan.start_scan();
    settle();
    ASSERT_TRUE(scan.state().result) << last_message();
    for (WorkspaceModule* m : studio_->workspaces())
      for (NodeId id : m->referenced_nodes())
        EXPECT_TRUE(studio_->scene().contains(id)) << m->info().name << " " << id;
    ASSERT_FALSE(groom.referenced_nodes().empty());
    ASSERT_FALSE(animate.referenced_nodes().empty()) << last_message();
    ASSERT_FALSE(scan.referenced_nodes().empty());
  }
  void expect_no_old_nodes(const char* after) {
    for (WorkspaceModule* m : studio_->workspaces())
      EXPECT_TRUE(m->referenced_nodes().empty()) << m->info().name << " after " << after;
  }

  test::FakeEngine engine_;
  std::unique_ptr<Studio> studio_;
};

TEST_F(WorkspaceModulesTest, NewAndOpenLeaveNoNodeOfTheOldScene) {
  const fs::path project = test::output_dir("workspace_modules") / "plain.ssproj";
  studio_->load_demo_now("wavy");
  save_project(studio_->scene(), project, studio_->studio_state());

  fill_workspaces();
  studio_->new_scene();
  expect_no_old_nodes("New");

  fill_workspaces();
  std::string error;
  ASSERT_TRUE(studio_->open_project_now(project, &error)) << error;
  expect_no_old_nodes("Open");
  // The scan's mesh is gone with its scene: nothing of the new scene is picked in its place.
  const auto selection = studio_->scene().selection();
  studio_->module<ScanWorkspace>().send_scan_to_groom();
  EXPECT_EQ(studio_->scene().selection(), selection);
  EXPECT_NE(last_message().find("no scan mesh"), std::string::npos) << last_message();
}

// Each entry of every table, in the workspace where it applies, is what its chord runs, and the
// help overlay lists it with the same chord and action.
TEST_F(WorkspaceModulesTest, EveryShortcutIsInTheHelpAndIsWhatItsChordRuns) {
  studio_->load_demo_now("straight");
  const std::vector<HelpRow> rows = help_overlay_rows(studio_->shortcuts(), studio_->workspaces());
  const auto listed = [&](const std::string& section, const Shortcut& s) {
    for (const HelpRow& r : rows)
      if (r.section == section && r.keys == chord_label(s) && r.action == s.action) return true;
    return false;
  };
  std::size_t checked = 0;
  const auto check = [&](const std::string& section, const Shortcut& s, Workspace where) {
    EXPECT_TRUE(listed(section, s)) << section << ": " << chord_label(s);
    studio_->set_workspace(where);
    const KeyEvent e{s.key, s.ctrl, s.shift, false, s.scope == ShortcutScope::Viewport};
    const Shortcut* hit =
        match_shortcut({&studio_->module(where).shortcuts(), &studio_->shortcuts()}, e);
    EXPECT_EQ(hit, &s) << section << ": " << chord_label(s) << " runs another entry";
    ++checked;
  };
  // The studio's own entries apply in every workspace; Fit adds none of its own.
  for (const Shortcut& s : studio_->shortcuts()) check("Studio", s, Workspace::Fit);
  studio_->module<CaptureWorkspace>().state().image_view = true;  // its F fits the picture
  for (WorkspaceModule* m : studio_->workspaces())
    for (const Shortcut& s : m->shortcuts()) check(m->info().name, s, m->info().id);
  EXPECT_GE(checked, studio_->shortcuts().size() + 9);
}

// The keys as a user presses them, through ImGui's input, reach the commands.
TEST_F(WorkspaceModulesTest, KeysPressedThroughImGuiRunTheirCommands) {
  ImGuiContext* gui = create_gui_context();
  unsigned char* pixels = nullptr;
  int w = 0, h = 0;
  ImGui::GetIO().Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);
  KeyBindings keys;
  for (int i = 0; i < kKeyCount; ++i) keys.native[static_cast<std::size_t>(i)] = 100 + i;
  studio_->set_key_bindings(keys);
  studio_->load_demo_now("straight");
  const auto frame = [&](std::optional<Key> key = {}, bool ctrl = false, bool shift = false) {
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(1280, 720);
    io.DeltaTime = 1.f / 60.f;
    io.MousePos = ImVec2(-FLT_MAX, -FLT_MAX);
    for (int i = 0; i < kKeyCount; ++i) io.KeysDown[100 + i] = key && static_cast<int>(*key) == i;
    io.KeyCtrl = ctrl;
    io.KeyShift = shift;
    ImGui::NewFrame();
    studio_->build_ui();
    ImGui::Render();
    studio_->tick(0.0, true);
  };
  const auto press = [&](Key key, bool ctrl = false, bool shift = false) {
    frame(key, ctrl, shift);
    frame();
  };
  frame();
  press(Key::Digit3, true);
  EXPECT_EQ(studio_->workspace(), Workspace::Groom);
  press(Key::D);
  EXPECT_EQ(studio_->module<GroomWorkspace>().state().tool, GroomTool::Draw);
  press(Key::Q);
  EXPECT_EQ(studio_->module<GroomWorkspace>().state().tool, GroomTool::Select);
  press(Key::F1);
  EXPECT_TRUE(studio_->viewport().show_help);
  press(Key::F1);
  EXPECT_FALSE(studio_->viewport().show_help);
  const NodeId id = studio_->scene().order().front();
  const std::string name = studio_->scene().find(id)->name;
  studio_->undo().begin("Rename");
  studio_->scene().set_name(id, "renamed");
  studio_->undo().commit();
  press(Key::Z, true);
  EXPECT_EQ(studio_->scene().find(id)->name, name);
  press(Key::Z, true, true);
  EXPECT_EQ(studio_->scene().find(id)->name, "renamed");
  press(Key::Digit1, true);
  EXPECT_EQ(studio_->workspace(), Workspace::Capture);
  ImGui::DestroyContext(gui);
}

TEST_F(WorkspaceModulesTest, BadWorkspaceStatesOpenWithDefaultsAndAMessage) {
  studio_->load_demo_now("straight");
  nlohmann::json state = studio_->studio_state();
  ASSERT_TRUE(state["workspaces"].contains("fit"));
  state["workspaces"]["fit"] = {{"version", 99}};     // a newer version
  state["workspaces"]["groom"] = "not an object";     // malformed
  state["workspaces"]["animate"]["budget_mib"] = -5;  // out of range
  state["workspaces"].erase("scan");                  // missing
  state["workspaces"]["capture"]["camera"] = 3;       // fine: kept
  const fs::path project = test::output_dir("workspace_modules") / "bad_states.ssproj";
  save_project(studio_->scene(), project, state);

  studio_->module<FitWorkspace>().state().job.solver.iterations = 77;
  studio_->module<GroomWorkspace>().state().fibre_count = 1234;
  std::string error;
  ASSERT_TRUE(studio_->open_project_now(project, &error)) << error;
  EXPECT_GT(studio_->scene().size(), 0u);
  EXPECT_TRUE(said("Fit settings were unreadable")) << last_message();
  EXPECT_TRUE(said("Groom settings were unreadable"));
  EXPECT_TRUE(said("Animate settings were unreadable"));
  EXPECT_FALSE(said("Scan settings"));
  EXPECT_EQ(studio_->module<FitWorkspace>().state().job.solver.iterations,
            fit::FitJobOptions{}.solver.iterations);
  EXPECT_EQ(studio_->module<GroomWorkspace>().state().fibre_count, GroomViewState{}.fibre_count);
  EXPECT_EQ(studio_->module<CaptureWorkspace>().state().camera, 3);
}

TEST_F(WorkspaceModulesTest, ProjectsOfTheFormerLayoutKeepTheirGroomOptions) {
  studio_->load_demo_now("straight");
  const nlohmann::json state = {{"workspace", "groom"},
                                {"groom", {{"fibre_count", 4321}, {"clump", 0.25}}}};
  const fs::path project = test::output_dir("workspace_modules") / "former.ssproj";
  save_project(studio_->scene(), project, state);
  std::string error;
  ASSERT_TRUE(studio_->open_project_now(project, &error)) << error;
  EXPECT_EQ(studio_->module<GroomWorkspace>().state().fibre_count, 4321);
  EXPECT_FLOAT_EQ(studio_->module<GroomWorkspace>().state().fibres.clump, 0.25f);
  EXPECT_FALSE(said("unreadable")) << last_message();
}

TEST_F(WorkspaceModulesTest, StatesRoundTripThroughAProject) {
  studio_->load_demo_now("straight");
  studio_->module<FitWorkspace>().state().job.solver.iterations = 123;
  studio_->module<FitWorkspace>().state().job.init = fit::InitMethod::Grow;
  studio_->module<GroomWorkspace>().state().fibre_count = 777;
  studio_->module<AnimateWorkspace>().state().budget_mib = 64;
  studio_->module<ScanWorkspace>().state().options.max_refine_iterations = 3;
  const fs::path project = test::output_dir("workspace_modules") / "round_trip.ssproj";
  save_project(studio_->scene(), project, studio_->studio_state());
  studio_->new_scene();
  studio_->module<FitWorkspace>().reset_state();
  std::string error;
  ASSERT_TRUE(studio_->open_project_now(project, &error)) << error;
  EXPECT_EQ(studio_->module<FitWorkspace>().state().job.solver.iterations, 123);
  EXPECT_EQ(studio_->module<FitWorkspace>().state().job.init, fit::InitMethod::Grow);
  EXPECT_EQ(studio_->module<GroomWorkspace>().state().fibre_count, 777);
  EXPECT_EQ(studio_->module<AnimateWorkspace>().state().budget_mib, 64);
  EXPECT_EQ(studio_->module<ScanWorkspace>().state().options.max_refine_iterations, 3);
  EXPECT_FALSE(said("unreadable")) << last_message();
}

}  // namespace
}  // namespace ss
