// The strand-studio command line as a user meets it: help, errors, exit codes, outputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "app/cli/cli.hpp"
#include "core/io/png_image.hpp"
#include "support/captured_run.hpp"
#include "support/test_paths.hpp"

namespace ss {
namespace {

std::string studio() {
  return test::shell_quote(test::studio_binary().string());
}

TEST(Cli, HelpListsSubcommandsAndEachHasHelp) {
  const auto help = test::run_command(studio() + " --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* sub : {"studio", "snapshot", "demo"}) {
    EXPECT_NE(help.output.find(sub), std::string::npos) << sub;
    const auto sub_help = test::run_command(studio() + " " + sub + " --help");
    EXPECT_EQ(sub_help.exit_code, 0) << sub;
    EXPECT_NE(sub_help.output.find("usage: strand-studio"), std::string::npos) << sub;
  }
}

TEST(Cli, HelpPutsEverySubcommandOnItsOwnLineWithItsSummary) {
  const test::Outcome help = test::run_captured(cli::run, {"--help"});
  ASSERT_EQ(help.code, 0);
  std::vector<std::string> lines;
  std::istringstream in(help.out);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::size_t column = std::string::npos;
  for (const cli::Subcommand& s : cli::subcommands()) {
    bool found = false;
    for (const std::string& line : lines) {
      if (line.rfind("  " + s.name + " ", 0) != 0) continue;
      const std::size_t at = line.find(s.summary);
      ASSERT_NE(at, std::string::npos) << line;
      EXPECT_EQ(line.substr(at), s.summary) << line;
      // The summaries start in one column, past the longest name.
      if (column == std::string::npos) column = at;
      EXPECT_EQ(at, column) << line;
      EXPECT_GT(at, 2 + s.name.size()) << line;
      found = true;
    }
    EXPECT_TRUE(found) << s.name << " in\n" << help.out;
  }
}

// Usage errors and --help are answered by the one dispatcher, the same way for every subcommand.
TEST(Cli, EverySubcommandHandlesHelpAndUsageErrorsTheSameWay) {
  ASSERT_GE(cli::subcommands().size(), 14u);
  for (const cli::Subcommand& s : cli::subcommands()) {
    const std::string prefix = "strand-studio " + s.name + ": ";
    const test::Outcome unknown = test::run_captured(cli::run, {s.name, "--no-such-option"});
    EXPECT_EQ(unknown.code, 2) << s.name;
    EXPECT_EQ(unknown.err, prefix + "unknown option --no-such-option (see --help)\n") << s.name;
    EXPECT_EQ(unknown.out, "") << s.name;

    const auto valued = std::find_if(s.options.begin(), s.options.end(),
                                     [](const cli::OptionSpec& o) { return !o.value.empty(); });
    ASSERT_NE(valued, s.options.end()) << s.name;
    const test::Outcome missing = test::run_captured(cli::run, {s.name, "--" + valued->name});
    EXPECT_EQ(missing.code, 2) << s.name;
    EXPECT_EQ(missing.err, prefix + "--" + valued->name + " needs a value (" + valued->value +
                               ") (see --help)\n")
        << s.name;

    const test::Outcome help = test::run_captured(cli::run, {s.name, "--help"});
    EXPECT_EQ(help.code, 0) << s.name;
    EXPECT_EQ(help.err, "") << s.name;
    EXPECT_EQ(help.out.rfind("usage: " + s.usage + "\n", 0), 0u) << help.out;
    EXPECT_NE(help.out.find(s.summary), std::string::npos) << help.out;
    for (const cli::OptionSpec& o : s.options)
      EXPECT_NE(help.out.find("  --" + o.name), std::string::npos) << s.name << " --" << o.name;
  }
}

TEST(Cli, WorkspaceNamesListEveryWorkspace) {
  const std::string all = "capture, scan, groom, fit or animate";
  const test::Outcome bad = test::run_captured(
      cli::run, {"snapshot", "--demo", "wavy", "--workspace", "attic", "--out", "x.png"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("(" + all + ")"), std::string::npos) << bad.err;
  for (const char* sub : {"studio", "snapshot"}) {
    const test::Outcome help = test::run_captured(cli::run, {sub, "--help"});
    EXPECT_NE(help.out.find(all), std::string::npos) << help.out;
  }
}

TEST(Cli, UnknownThingsFailWithOneLine) {
  for (const std::string args :
       {"frobnicate", "snapshot --demo wavy --out x.png --bogus", "snapshot --demo wavy",
        "snapshot --size 12 --demo wavy --out a.png",
        "snapshot --demo wavy --project p.ssproj --out a.png",
        "snapshot --demo wavy --orbit 1,2 --out a.png", "studio notes.txt",
        "snapshot --demo wavy --import notes.txt --out a.png"}) {
    const auto r = test::run_command(studio() + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_EQ(test::line_count(r.output), 1) << args << ": " << r.output;
  }
}

TEST(Cli, SnapshotWritesThePng) {
  const auto out = test::output_dir("cli") / "snap.png";
  std::filesystem::remove(out);
  const auto r = test::run_command(
      studio() + " snapshot --demo curly --workspace fit --orbit 30,10,1.1 --size 320x200 --out " +
      test::shell_quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Image8 image = read_png8(out);
  EXPECT_EQ(image.width, 320);
  EXPECT_EQ(image.height, 200);
}

TEST(Cli, BadOutputOrProjectFailsAndOverwritesNothing) {
  const auto dir = test::output_dir("cli_bad");
  const auto r1 =
      test::run_command(studio() + " snapshot --demo wavy --out /nonexistent/dir/a.png");
  EXPECT_EQ(r1.exit_code, 1) << r1.output;
  EXPECT_EQ(test::line_count(r1.output), 1) << r1.output;
  EXPECT_NE(r1.output.find("/nonexistent/dir"), std::string::npos);

  const auto corrupt = dir / "corrupt.ssproj";
  std::ofstream(corrupt) << "not a project at all";
  const auto out = dir / "keep.png";
  std::ofstream(out) << "previous contents";
  const auto r2 =
      test::run_command(studio() + " snapshot --project " + test::shell_quote(corrupt.string()) +
                        " --out " + test::shell_quote(out.string()));
  EXPECT_EQ(r2.exit_code, 1) << r2.output;
  EXPECT_EQ(test::line_count(r2.output), 1) << r2.output;
  EXPECT_NE(r2.output.find("corrupt.ssproj"), std::string::npos) << r2.output;
  std::ifstream in(out);
  std::string kept((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(kept, "previous contents");

  const auto r3 = test::run_command(studio() + " snapshot --project " +
                                    test::shell_quote((dir / "missing.ssproj").string()) +
                                    " --out " + test::shell_quote(out.string()));
  EXPECT_EQ(r3.exit_code, 1) << r3.output;
  EXPECT_NE(r3.output.find("missing.ssproj"), std::string::npos) << r3.output;
}

TEST(Cli, ConvertBetweenStrandFormats) {
  const auto dir = test::output_dir("cli_convert");
  const auto obj = dir / "two.obj";
  std::ofstream(obj)
      << "v 0 0 0\nv 0 -0.1 0\nv 0 -0.2 0.01\nv 0.05 0 0\nv 0.05 -0.1 0\nl 1 2 3\nl 4 5\n";
  const auto hair = dir / "two.hair";
  const auto back = dir / "back.obj";
  std::filesystem::remove(hair);
  auto r = test::run_command(studio() + " convert " + test::shell_quote(obj.string()) + " " +
                             test::shell_quote(hair.string()) + " --scale 1 --up y");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run_command(studio() + " convert " + test::shell_quote(hair.string()) + " " +
                        test::shell_quote(back.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(back);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("l 1 2 3"), std::string::npos) << text;
  r = test::run_command(studio() + " convert " + test::shell_quote(obj.string()) + " out.xyz");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = test::run_command(studio() + " convert " + test::shell_quote((dir / "none.hair").string()) +
                        " " + test::shell_quote(back.string()));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(test::line_count(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("none.hair"), std::string::npos) << r.output;
}

TEST(Cli, MetricsOfASetAgainstItselfArePerfect) {
  const auto dir = test::output_dir("cli_metrics");
  const auto obj = dir / "gt.obj";
  std::ofstream out(obj);
  for (int s = 0; s < 20; ++s)
    for (int i = 0; i < 30; ++i) out << "v " << 0.01 * s << " " << -0.005 * i << " 0\n";
  for (int s = 0; s < 20; ++s) {
    out << "l";
    for (int i = 1; i <= 30; ++i) out << " " << s * 30 + i;
    out << "\n";
  }
  out.close();
  const auto json = dir / "table.json";
  std::filesystem::remove(json);
  const auto r = test::run_command(studio() + " metrics --pred " + test::shell_quote(obj.string()) +
                                   " --gt " + test::shell_quote(obj.string()) + " --json " +
                                   test::shell_quote(json.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("100.00%"), std::string::npos) << r.output;
  std::ifstream in(json);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  for (const char* key :
       {"\"2/20\"", "\"3/30\"", "\"4/40\"", "\"precision\"", "\"recall\"", "\"f\""})
    EXPECT_NE(text.find(key), std::string::npos) << key << " in " << text;
  const auto bad =
      test::run_command(studio() + " metrics --pred " + test::shell_quote(obj.string()));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
}

TEST(Cli, WithoutDisplayTheStudioRunsTheHeadlessDemo) {
  const auto dir = test::output_dir("cli_nodisplay") / "demo";
  std::filesystem::remove_all(dir);
  const auto r =
      test::run_command("env -u DISPLAY -u WAYLAND_DISPLAY " + studio() +
                        " --demo straight --demo-out " + test::shell_quote(dir.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("no display"), std::string::npos) << r.output;
  for (const char* name :
       {"capture.png", "groom.png", "fit.png", "animate.png", "report.md", "report.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / name)) << name;
}

}  // namespace
}  // namespace ss
