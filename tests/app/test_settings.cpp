// UI settings persist between runs and a damaged file falls back to defaults with a warning.
#include <gtest/gtest.h>

#include <fstream>

#include "app/settings.hpp"
#include "support/test_paths.hpp"

namespace ss {
namespace {

TEST(Settings, RoundTrip) {
  const auto dir = test::output_dir("settings") / "roundtrip";
  std::filesystem::remove_all(dir);
  StudioSettings s;
  s.window_width = 1600;
  s.window_height = 900;
  s.workspace = Workspace::Fit;
  s.view[static_cast<int>(Workspace::Fit)].strand_style = StrandStyle::Points;
  s.view[static_cast<int>(Workspace::Capture)].show_grid = false;
  s.last_directory = "/tmp/projects";
  save_settings(dir, s);
  std::string warning;
  const StudioSettings loaded = load_settings(dir, &warning);
  EXPECT_TRUE(warning.empty()) << warning;
  EXPECT_EQ(loaded.window_width, 1600);
  EXPECT_EQ(loaded.window_height, 900);
  EXPECT_EQ(loaded.workspace, Workspace::Fit);
  EXPECT_EQ(loaded.view[static_cast<int>(Workspace::Fit)].strand_style, StrandStyle::Points);
  EXPECT_FALSE(loaded.view[static_cast<int>(Workspace::Capture)].show_grid);
  EXPECT_EQ(loaded.last_directory, "/tmp/projects");
}

TEST(Settings, MissingFileGivesDefaultsQuietly) {
  std::string warning;
  const StudioSettings s = load_settings(test::output_dir("settings") / "nothing-here", &warning);
  EXPECT_TRUE(warning.empty());
  EXPECT_EQ(s.window_width, StudioSettings{}.window_width);
}

TEST(Settings, DamagedOrHostileFileGivesDefaultsAndAWarning) {
  const auto dir = test::output_dir("settings") / "damaged";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "settings.json") << "{\"window_width\": \"wide\", ";
  std::string warning;
  StudioSettings s = load_settings(dir, &warning);
  EXPECT_NE(warning.find("settings.json"), std::string::npos) << warning;
  EXPECT_NE(warning.find("not valid JSON"), std::string::npos) << warning;
  EXPECT_EQ(warning.find("json.exception"), std::string::npos) << warning;
  EXPECT_EQ(s.window_width, StudioSettings{}.window_width);
  // A value of the wrong type, in the studio's words.
  std::ofstream(dir / "settings.json") << R"({"window_width": "wide"})";
  warning.clear();
  s = load_settings(dir, &warning);
  EXPECT_EQ(warning, (dir / "settings.json").string() +
                         ": a setting has a value of the wrong type; settings ignored");
  // Absurd values are clamped rather than trusted.
  std::ofstream(dir / "settings.json") << R"({"window_width": 100000000, "window_height": -5,
      "workspace": "nonsense", "view": {"groom": {"ribbon_width": 1e30}}})";
  warning.clear();
  s = load_settings(dir, &warning);
  EXPECT_TRUE(warning.empty()) << warning;
  EXPECT_LE(s.window_width, 16384);
  EXPECT_GE(s.window_height, 240);
  EXPECT_EQ(s.workspace, StudioSettings{}.workspace);
  EXPECT_LE(s.view[static_cast<int>(Workspace::Groom)].ribbon_width, 1e-2f);
}

}  // namespace
}  // namespace ss
