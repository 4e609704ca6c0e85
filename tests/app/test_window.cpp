// The window under Xvfb shows the same pixels as the headless snapshot of the same request.
#include <gtest/gtest.h>

#include "app/headless.hpp"
#include "app/workspace_registry.hpp"
#include "core/io/autosave_store.hpp"
#include "core/io/image_compare.hpp"
#include "core/io/project_file.hpp"
#include "core/io/strand_file.hpp"
#include "support/test_paths.hpp"

#include <fstream>
#include <sstream>

namespace ss {
namespace {

bool have_xvfb() {
  return test::run_command("command -v xvfb-run").exit_code == 0;
}

TEST(Window, MatchesHeadlessSnapshotUnderXvfb) {
  if (!have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed";
  const auto dir = test::output_dir("window");
  for (Workspace w : {Workspace::Groom, Workspace::Capture}) {
    const auto shot = dir / (std::string(workspace_id(w)) + "_window.png");
    std::filesystem::remove(shot);
    // In the sanitizer build, leak checking is off for the windowed process only: GLX loads the
    // Mesa driver with dlopen and glfwTerminate unloads it, so its lifetime allocations show up
    // as leaks from an unknown module that no suppression can name.
    const auto r = test::run_command(
        "ASAN_OPTIONS=detect_leaks=0 xvfb-run -a -s '-screen 0 1400x900x24' " +
        test::shell_quote(test::studio_binary().string()) + " --demo wavy --workspace " +
        workspace_id(w) + " --size 960x540 --frames 3 --screenshot " +
        test::shell_quote(shot.string()));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Image8 window = read_png8(shot);
    SnapshotRequest request;
    request.demo = "wavy";
    request.workspace = w;
    request.width = 960;
    request.height = 540;
    const Image8 snapshot = render_snapshot(request);
    write_png(dir / (std::string(workspace_id(w)) + "_snapshot.png"), snapshot);
    const ImageDiff diff = compare_images(window, snapshot, 8);
    ASSERT_TRUE(diff.same_size) << window.width << "x" << window.height;
    EXPECT_LT(diff.differing_fraction, 0.003) << diff.differing_pixels << " pixels differ";
    if (diff.differing_pixels)
      write_png(dir / (std::string(workspace_id(w)) + "_diff.png"), diff.diff);
  }
}

// SIGTERM to a studio with unsaved work (an import): it leaves through the quit path, the lock
// released and the work autosaved, and the next start offers it.
TEST(Window, SigtermKeepsUnsavedWorkAndReleasesTheLock) {
  if (!have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed";
  const auto dir = test::output_dir("window_sigterm");
  const auto state = dir / "state";
  std::filesystem::remove_all(state);
  const auto strands = dir / "imported.hair";
  write_strands(strands, StrandSetData::from_polylines({{{0, 1.6f, 0}, {0, 1.5f, 0.02f}},
                                                        {{0.02f, 1.6f, 0}, {0.02f, 1.45f, 0}}}));
  const auto log = dir / "studio.log";
  // The studio's own pid is in its session lock; the script signals that process, not xvfb-run.
  const std::string script =
      "STRAND_STUDIO_STATE_DIR=" + test::shell_quote(state.string()) +
      " ASAN_OPTIONS=detect_leaks=0 xvfb-run -a -s '-screen 0 1024x768x24' " +
      test::shell_quote(test::studio_binary().string()) + " --demo straight " +
      test::shell_quote(strands.string()) + " --size 640x480 > " + test::shell_quote(log.string()) +
      " 2>&1 & "
      "for i in $(seq 1200); do grep -q 'scene ready' " +
      test::shell_quote(log.string()) +
      " && break; sleep 0.1; done; "
      "lock=$(ls " +
      test::shell_quote((state / "autosave").string()) +
      "/session-*.lock); "
      "pid=${lock##*session-}; kill -TERM ${pid%.lock}; wait";
  const auto r = test::run_command("bash -c " + test::shell_quote(script));
  std::ifstream in(log);
  std::stringstream said;
  said << in.rdbuf();
  EXPECT_EQ(r.exit_code, 0) << r.output << said.str();
  EXPECT_NE(said.str().find("strand-studio: stopped by SIGTERM; unsaved changes autosaved to "),
            std::string::npos)
      << said.str();
  for (const auto& entry : std::filesystem::directory_iterator(state / "autosave"))
    EXPECT_EQ(entry.path().extension(), ".ssproj") << "left behind: " << entry.path();
  AutosaveStore next(state / "autosave");
  next.begin_session();
  ASSERT_TRUE(next.has_recoverable());
  Scene recovered;
  load_project(next.recoverable_path(), recovered);
  EXPECT_EQ(recovered.nodes_of_kind(NodeKind::StrandSet).size(), 2u);  // the demo's and the import
  next.end_session();
}

}  // namespace
}  // namespace ss
