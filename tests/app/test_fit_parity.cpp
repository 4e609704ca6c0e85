// The `fit` command and the Fit workspace run one pipeline (fit::prepare_fit): for the same
// capture and options they write byte-identical strands and report the same P/R/F, on a capture
// in metres with y up and on the same capture stored in centimetres with z up.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

#include "app/cli/fit_command.hpp"
#include "app/studio.hpp"
#include "app/workspaces/fit_workspace.hpp"
#include "core/capture/capture_folder.hpp"
#include "core/io/colmap_model.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/strand_file.hpp"
#include "core/synthetic/synth_capture.hpp"
#include "support/captured_run.hpp"
#include "support/fake_engine.hpp"
#include "support/test_paths.hpp"

namespace fs = std::filesystem;

namespace ss {
namespace {

const fs::path& metre_capture() {
  static const fs::path dir = [] {
    const fs::path d = test::own_output_dir("fit_parity") / "capture_m";
    fs::remove_all(d);
    synthetic::SynthCaptureOptions o;
    o.out = d;
    o.views = 4;
    o.width = o.height = 96;
    o.strands = 300;
    synthetic::write_synthetic_capture(o);
    return d;
  }();
  return dir;
}

// The capture of metre_capture() as a tool working in centimetres with z up would store it: the
// loader's conversion (scale, then (x, y, z) -> (x, z, -y)) undone on every file.
const fs::path& centimetre_z_up_capture() {
  static const fs::path dir = [] {
    const fs::path src = metre_capture(), d = test::own_output_dir("fit_parity") / "capture_cm";
    fs::remove_all(d);
    fs::copy(src, d, fs::copy_options::recursive);
    Eigen::Matrix3d to_y_up;
    to_y_up << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    CameraRigData rig = scan_capture_folder(src).rig;
    for (Camera& c : rig.cameras) {
      c.rotation = Eigen::Quaterniond(c.rotation.toRotationMatrix() * to_y_up).normalized();
      c.translation /= 0.01;
    }
    write_colmap_text(rig, d / "sparse" / "0");
    const Eigen::Matrix3f back = to_y_up.transpose().cast<float>() * 100.f;
    StrandSetData strands = read_strands(src / "strands.hair", StrandImportOptions{1.f, 'y'});
    for (Eigen::Index i = 0; i < strands.positions.rows(); ++i)
      strands.positions.row(i) = (back * strands.positions.row(i).transpose()).transpose();
    write_strands(d / "strands.hair", strands);
    MeshData head = read_mesh_file(src / "head.obj");
    for (auto v : head.mesh.vertices()) {
      const auto p = head.mesh.point(v);
      const Eigen::Vector3f q = back * Eigen::Vector3f(p[0], p[1], p[2]);
      head.mesh.set_point(v, TriMesh::Point(q.x(), q.y(), q.z()));
    }
    write_mesh_file(d / "head.obj", head);
    std::ifstream in(src / "capture.json");
    nlohmann::json meta = nlohmann::json::parse(in);
    meta["units"] = "cm";
    meta["up"] = "z";
    std::ofstream(d / "capture.json") << meta.dump(2);
    return d;
  }();
  return dir;
}

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct FitOutput {
  std::string strands;    // the written .ply's bytes
  std::vector<double> f;  // F at 2/20, 3/30, 4/40, percent
};

FitOutput fit_with_command(const fs::path& capture, const std::string& name) {
  const fs::path out = test::output_dir("fit_parity") / (name + "_cli.ply");
  const fs::path report = test::output_dir("fit_parity") / (name + "_cli.json");
  const test::Outcome r = test::run_captured(
      cli::run_fit, {"--capture", capture.string(), "--iterations", "12", "--strands", "80",
                     "--out", out.string(), "--report", report.string()});
  EXPECT_EQ(r.code, 0) << r.err << r.out;
  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in);
  FitOutput o{file_bytes(out), {}};
  for (const char* key : {"2/20", "3/30", "4/40"}) o.f.push_back(j["metrics"][key]["f"]);
  return o;
}

FitOutput fit_in_workspace(const fs::path& capture, const std::string& name) {
  test::FakeEngine engine;
  Studio studio(engine, StudioOptions{});
  std::string error;
  EXPECT_TRUE(studio.open_capture_now(capture, &error)) << error;
  FitWorkspace& fit = studio.module<FitWorkspace>();
  fit.state().job.solver.iterations = 12;
  fit.state().job.init_options.strands = 80;
  fit.start_fit();
  while (!studio.jobs().idle() || fit.busy()) {
    studio.jobs().wait_all();
    studio.tick(0.0, false);
  }
  studio.tick(0.0, false);
  const Node* node = studio.scene().find(fit.state().fit_node);
  EXPECT_TRUE(node) << (studio.messages().empty() ? "" : studio.messages().back().text);
  const fs::path out = test::output_dir("fit_parity") / (name + "_studio.ply");
  if (node) write_strands(out, *node->as<StrandSetData>());
  FitOutput o{file_bytes(out), {}};
  const FitRun& run = *fit.state().run;
  std::lock_guard<std::mutex> lock(run.mutex);
  EXPECT_FALSE(run.prf.empty());
  if (!run.prf.empty())
    for (const PrfScore& s : run.prf.back().second) o.f.push_back(100 * s.f);
  return o;
}

void expect_same(const FitOutput& cli, const FitOutput& studio) {
  EXPECT_FALSE(cli.strands.empty());
  EXPECT_TRUE(cli.strands == studio.strands) << "the strand files differ";
  ASSERT_EQ(cli.f.size(), 3u);
  ASSERT_EQ(studio.f.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(cli.f[i], studio.f[i], 1e-9) << i;
}

TEST(FitParity, CommandAndWorkspaceAgreeOnAMetreCapture) {
  expect_same(fit_with_command(metre_capture(), "m"), fit_in_workspace(metre_capture(), "m"));
}

TEST(FitParity, CommandAndWorkspaceAgreeOnACentimetreZUpCapture) {
  const FitOutput cli = fit_with_command(centimetre_z_up_capture(), "cm");
  expect_same(cli, fit_in_workspace(centimetre_z_up_capture(), "cm"));
  // The ground truth is read in the capture's units and axes: the scores are those of the same
  // capture in metres (a truth read as stored would be 100 times too large and score 0).
  const FitOutput metres = fit_with_command(metre_capture(), "m_again");
  ASSERT_EQ(metres.f.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(cli.f[i], metres.f[i], 2.0) << i;
  EXPECT_GT(cli.f[2], 1.0);
}

}  // namespace
}  // namespace ss
