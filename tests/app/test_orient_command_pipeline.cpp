// `strand-studio orient` with its stages overlapped: --no-preview, and one clear error line (and
// no leftovers) for an output folder that cannot be written or a damaged photo, run as a user
// runs it (the built executable, with a time limit so that a hang fails the test).
#include "core/io/png_image.hpp"
#include "support/stripe_photo.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace fs = std::filesystem;

namespace ss {
namespace {

// The command with a time limit (coreutils timeout: exit 124 when it had to stop it).
test::CommandResult orient(const std::vector<std::string>& args) {
  std::string line = "timeout 120 " + test::shell_quote(test::studio_binary().string()) + " orient";
  for (const auto& a : args) {
    line += ' ';
    line += test::shell_quote(a);
  }
  return test::run_command(line + " 2>&1");
}

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

bool has_temporaries(const fs::path& dir) {
  for (const auto& f : fs::recursive_directory_iterator(dir))
    if (f.path().filename().string().find(".tmp-") != std::string::npos) return true;
  return false;
}

TEST(OrientCommandPipeline, NoPreviewWritesTwoOutputsAndSkipsOnThem) {
  const fs::path dir = test::fresh_output_dir("orient_command_pipeline", "no_preview");
  fs::create_directories(dir / "images");
  for (const char* stem : {"a", "b"})
    write_png(dir / "images" / (std::string(stem) + ".png"), test::stripe_photo(40, 32, 30));
  const fs::path out = dir / "out";
  const auto r =
      orient({"--images", (dir / "images").string(), "--out", out.string(), "--no-preview"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 written"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_regular_file(out / "orientation" / "a.png"));
  EXPECT_TRUE(fs::is_regular_file(out / "variance" / "b.tiff"));
  EXPECT_FALSE(fs::exists(out / "preview"));
  EXPECT_EQ(r.output.find((out / "preview").string()), std::string::npos) << r.output;
  const auto again =
      orient({"--images", (dir / "images").string(), "--out", out.string(), "--no-preview"});
  EXPECT_NE(again.output.find("0 written, 2 skipped"), std::string::npos) << again.output;
  // Without --no-preview the previews are missing, so both are computed again.
  const auto full = orient({"--images", (dir / "images").string(), "--out", out.string()});
  EXPECT_NE(full.output.find("2 written"), std::string::npos) << full.output;
  EXPECT_TRUE(fs::is_regular_file(out / "preview" / "a.png"));
}

TEST(OrientCommandPipeline, UnwritableFolderAndDamagedPhotoGetOneLineEach) {
  const fs::path dir = test::fresh_output_dir("orient_command_pipeline", "errors");
  const fs::path images = dir / "images", out = dir / "out";
  fs::create_directories(images);
  for (const char* stem : {"a", "b", "c"})
    write_png(images / (std::string(stem) + ".png"), test::stripe_photo(64, 48, 60));
  // b is damaged: cut in the middle of its image data.
  fs::resize_file(images / "b.png", fs::file_size(images / "b.png") / 2);
  const auto r = orient({"--images", images.string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(count_of(r.output, "strand-studio orient: "), 1) << r.output;
  EXPECT_NE(r.output.find("strand-studio orient: " + (images / "b.png").string()),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("2 written, 0 skipped (outputs exist), 1 failed"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out / "orientation" / "b.png"));

  // The variance folder cannot take files (even for root: it is a folder of /proc).
  const fs::path out2 = dir / "out2";
  fs::create_directories(out2);
  fs::create_directory_symlink("/proc/self", out2 / "variance");
  const auto w = orient({"--images", images.string(), "--out", out2.string()});
  EXPECT_EQ(w.exit_code, 1) << w.output;
  // a and c: one line each naming the file that could not be written; b: its own line.
  EXPECT_EQ(count_of(w.output, "strand-studio orient: "), 3) << w.output;
  for (const char* stem : {"a", "c"})
    EXPECT_NE(w.output.find("strand-studio orient: " +
                            (out2 / "variance" / (std::string(stem) + ".tiff")).string()),
              std::string::npos)
        << w.output;
  EXPECT_NE(w.output.find("0 written, 0 skipped (outputs exist), 3 failed"), std::string::npos)
      << w.output;
  // No photo keeps some of its outputs, nor a temporary.
  for (const char* sub : {"orientation", "preview"}) {
    EXPECT_TRUE(fs::is_empty(out2 / sub)) << sub;
  }
  EXPECT_FALSE(has_temporaries(out));
  EXPECT_FALSE(has_temporaries(out2 / "orientation"));
}

}  // namespace
}  // namespace ss
