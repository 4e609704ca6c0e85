// `strand-studio fit` through run_fit: end to end on a tiny synthetic capture (strands, report,
// metrics), and exit codes and messages for bad usage and input.
#include "app/cli/fit_command.hpp"

#include "core/io/strand_file.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include "support/captured_run.hpp"
#include "support/synthetic_capture.hpp"

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace ss::cli {
namespace {

namespace fs = std::filesystem;

using test::Outcome;

Outcome fit(const std::vector<std::string>& args) {
  return test::run_captured(run_fit, args);
}

const fs::path& capture() {
  static const fs::path dir = [] {
    return test::write_test_capture(test::own_output_dir("fit_command") / "capture", 4, 96, 96,
                                    300);
  }();
  return dir;
}

TEST(FitCommand, FitsATinyCaptureEndToEnd) {
  const fs::path out = test::output_dir("fit_command") / "fitted.ply";
  const fs::path report = test::output_dir("fit_command") / "report.json";
  fs::remove(out);
  fs::remove(report);
  const Outcome r = fit({"--capture", capture().string(), "--iterations", "12", "--strands", "80",
                         "--out", out.string(), "--gt", (capture() / "strands.hair").string(),
                         "--report", report.string()});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("computed orientation maps for 4 of 4 views"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("init groom: 80 strands of 100 points"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("iteration 12/12"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("final: 2 mm/20°"), std::string::npos) << r.out;

  const StrandSetData strands = read_strands(out, StrandImportOptions{1.0f, 'y'});
  EXPECT_EQ(strands.strand_count(), 80u);
  EXPECT_EQ(strands.point_count(), 8000u);

  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["iterations"].size(), 12u);
  for (const auto& it : j["iterations"]) {
    EXPECT_GE(it["seconds"].get<double>(), 0.0);
    for (const char* term :
         {"orientation", "mask", "chamfer", "volume", "length", "curvature", "total"})
      EXPECT_TRUE(it["loss"].contains(term)) << term;
  }
  EXPECT_GT(j["seconds_per_iteration"].get<double>(), 0.0);
  for (const char* key : {"2/20", "3/30", "4/40"})
    for (const char* field : {"precision", "recall", "f"}) {
      const double v = j["metrics"][key][field].get<double>();
      EXPECT_GE(v, 0.0);
      EXPECT_LE(v, 100.0);
    }
  EXPECT_TRUE(j.contains("initial_metrics"));
}

TEST(FitCommand, GrowInitialisation) {
  const fs::path out = test::output_dir("fit_command") / "grown.hair";
  const Outcome r = fit({"--capture", capture().string(), "--iterations", "2", "--strands", "40",
                         "--init", "grow", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("init grow: 40 strands"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_regular_file(out));
}

TEST(FitCommand, UsageErrors) {
  const std::string out = (test::output_dir("fit_command") / "x.hair").string();
  EXPECT_EQ(fit({"--iterations", "3", "--out", out}).code, 2);
  EXPECT_EQ(fit({"--capture", capture().string(), "--iterations", "3"}).code, 2);
  const Outcome r =
      fit({"--capture", capture().string(), "--iterations", "3", "--out", out, "--init", "truth"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown initialisation 'truth'"), std::string::npos) << r.err;
  EXPECT_EQ(fit({"--capture", capture().string(), "--iterations", "x", "--out", out}).code, 2);
  EXPECT_EQ(fit({"--capture", capture().string(), "--iterations", "3", "--out", "a.txt"}).code, 2);
  EXPECT_EQ(
      fit({"--capture", capture().string(), "--iterations", "3", "--out", out, "--bogus"}).code, 2);
  const Outcome help = fit({"--help"});
  EXPECT_EQ(help.code, 0);
  // --iterations may be left out: the fit's one set of defaults (fit::FitJobOptions) applies.
  EXPECT_NE(help.out.find("default 400"), std::string::npos) << help.out;
}

TEST(FitCommand, BadInputNamesTheFile) {
  const std::string out = (test::output_dir("fit_command") / "bad.hair").string();
  Outcome r = fit({"--capture", "/nonexistent/capture", "--iterations", "3", "--out", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/nonexistent/capture"), std::string::npos) << r.err;

  const fs::path broken = test::output_dir("fit_command") / "no_masks";
  fs::remove_all(broken);
  fs::copy(capture(), broken, fs::copy_options::recursive);
  fs::remove_all(broken / "masks" / "hair");
  r = fit({"--capture", broken.string(), "--iterations", "3", "--out", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no hair mask"), std::string::npos) << r.err;

  r = fit({"--capture", capture().string(), "--iterations", "3", "--out", out, "--gt",
           "/nonexistent/gt.hair"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/nonexistent/gt.hair"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace ss::cli
