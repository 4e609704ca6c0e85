// `strand-studio head` through its subcommand: a labelled PLY from a capture with and without
// head.obj, and exit codes and messages for bad usage and input.
#include "app/cli/head_command.hpp"

#include "core/io/mesh_file.hpp"
#include "support/captured_run.hpp"
#include "support/synthetic_capture.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace ss::cli {
namespace {

namespace fs = std::filesystem;

test::Outcome head(const std::vector<std::string>& args) {
  return test::run_captured(
      [](const std::vector<std::string>& words) {
        return run_subcommand(head_subcommand(), words);
      },
      args);
}

fs::path make_capture() {
  return test::write_test_capture(test::own_output_dir("head_command") / "capture", 10, 160, 160,
                                  1000);
}

TEST(HeadCommand, WritesALabelledHeadWithAndWithoutHeadObj) {
  const fs::path dir = make_capture();
  const fs::path out = dir / "labelled.ply";
  test::Outcome r = head({"--capture", dir.string(), "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("head.obj aligned to the visual hull"), std::string::npos) << r.out;
  MeshData written = read_mesh_file(out);
  ASSERT_TRUE(written.has_labels());
  EXPECT_GT(written.count_label(RegionLabel::Scalp), 500u);

  r = head({"--capture", dir.string(), "--template", "--out", out.string(), "--truth",
            (dir / "head_truth.ply").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("template bust fitted"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("scalp IoU 0."), std::string::npos) << r.out;
  written = read_mesh_file(out);
  EXPECT_GT(written.count_label(RegionLabel::Scalp), 500u);
}

TEST(HeadCommand, BadUsageAndInputSayWhat) {
  test::Outcome r = head({"--out", "x.ply"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--capture DIR is required"), std::string::npos) << r.err;
  r = head({"--capture", "somewhere", "--out", "x.txt"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(".ply or .obj"), std::string::npos) << r.err;
  const fs::path missing = test::output_dir("head_command") / "missing";
  r = head({"--capture", missing.string(), "--out", (missing / "h.ply").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(missing.string()), std::string::npos) << r.err;
}

}  // namespace
}  // namespace ss::cli
