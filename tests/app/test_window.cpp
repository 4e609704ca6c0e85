// The window under Xvfb shows the same pixels as the headless snapshot of the same request.
#include <gtest/gtest.h>

#include "app/headless.hpp"
#include "app/workspace_registry.hpp"
#include "core/io/image_compare.hpp"
#include "support/test_paths.hpp"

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

}  // namespace
}  // namespace ss
