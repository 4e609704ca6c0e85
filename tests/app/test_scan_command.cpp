// `strand-studio scan` run as a program on a reduced simulated capture: the mesh and the report
// with every key the issue lists, --help, usage errors exit 2 and bad folders exit 1 naming the
// file, each with one line.
#include "core/io/atomic_file.hpp"
#include "core/io/mesh_file.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace fs = std::filesystem;

namespace ss {
namespace {

test::CommandResult studio(const std::string& args) {
  return test::run_command(test::shell_quote(test::studio_binary().string()) + " " + args);
}

const fs::path& capture() {
  static const fs::path dir = [] {
    const fs::path d = test::own_output_dir("scan_command") / "capture";
    fs::remove_all(d);
    const auto r =
        studio("tof-sim --out " + test::shell_quote(d.string()) + " --views 4 --frames 6 --seed 3");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return d;
  }();
  return dir;
}

TEST(ScanCommand, WritesTheMeshAndTheReport) {
  const fs::path out = test::output_dir("scan_command") / "scan.ply";
  const fs::path report = test::output_dir("scan_command") / "report.json";
  fs::remove(out);
  fs::remove(report);
  const auto r = studio("scan --in " + test::shell_quote(capture().string()) + " --out " +
                        test::shell_quote(out.string()) + " --report " +
                        test::shell_quote(report.string()) + " --iterations 3 --depth 7");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("4 views, 6 frames each, with the simulator's truth"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("eps before"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("naive baseline"), std::string::npos) << r.output;
  const MeshData mesh = read_mesh_file(out);
  EXPECT_GT(mesh.mesh.n_faces(), 1000u);
  EXPECT_GT(mesh.count_label(RegionLabel::Hair), 0u);
  const auto j = nlohmann::json::parse(read_file_bytes(report));
  for (const char* key :
       {"eps_before_cm", "eps_after_cm", "eps_per_iteration_cm", "gt_mean_cm", "gt_p95_cm",
        "gt_hair_mean_cm", "naive_gt_hair_mean_cm", "seconds_total", "seconds_per_stage"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_LT(j["eps_after_cm"].get<double>(), j["eps_before_cm"].get<double>());
  EXPECT_EQ(j["eps_per_iteration_cm"].size(), 3u);
  EXPECT_TRUE(j["seconds_per_stage"].contains("poisson"));
}

TEST(ScanCommand, HelpUsageAndBadFolders) {
  const auto help = studio("scan --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--report FILE"), std::string::npos) << help.output;

  const auto usage = studio("scan --in x");
  EXPECT_EQ(usage.exit_code, 2);
  EXPECT_NE(usage.output.find("--out MESH is required"), std::string::npos) << usage.output;
  EXPECT_EQ(studio("scan --in x --out y.txt").exit_code, 2);
  EXPECT_EQ(studio("scan --in x --out y.ply --depth 20").exit_code, 2);

  const fs::path missing = test::output_dir("scan_command") / "no-such-capture";
  const auto bad = studio("scan --in " + test::shell_quote(missing.string()) + " --out " +
                          test::shell_quote((test::output_dir("scan_command") / "x.ply").string()));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find(missing.string()), std::string::npos) << bad.output;
  int lines = 0;
  for (char c : bad.output) lines += c == '\n';
  EXPECT_EQ(lines, 1) << bad.output;
}

}  // namespace
}  // namespace ss
