// The whole scan on a reduced simulated capture (4 views x 10 frames): ε drops, the mesh is
// closed and labelled, it is closer to the truth in the hair than the naive baseline, every stage
// is timed; a view that cannot be registered is left out and reported; bad input and cancel.
#include "core/scan/scan_pipeline.hpp"
#include "core/scan/tof_simulator.hpp"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

namespace ss::scan {
namespace {

TofSimOptions reduced() {
  TofSimOptions o;
  o.views = 4;
  o.frames = 10;
  o.strands = 1500;
  return o;
}

const TofCapture& capture() {
  static const TofCapture c = simulate_tof_capture(reduced());
  return c;
}

ScanOptions options() {
  ScanOptions o;
  o.poisson_helper = SS_POISSON_HELPER;
  o.poisson_depth = 7;
  return o;
}

bool closed(const MeshData& m) {
  for (const auto eh : m.mesh.edges())
    if (m.mesh.is_boundary(eh)) return false;
  return m.mesh.n_faces() > 0;
}

TEST(ScanPipeline, EndToEndEpsDropsAndHairBeatsTheBaseline) {
  std::vector<std::string> stages;
  std::vector<double> live;
  ScanProgress progress;
  progress.on_progress = [&](const std::string& stage, double fraction) {
    if (fraction == 0) stages.push_back(stage);
  };
  progress.on_iteration = [&](const std::vector<double>& eps) { live = eps; };
  const ScanResult r = run_scan(capture(), options(), &progress);
  const ScanReport& rep = r.report;
  std::printf("eps %.3f -> %.3f cm; hair %.3f cm vs naive %.3f cm; %.2f s\n", rep.eps_before_cm,
              rep.eps_after_cm, rep.gt_hair_mean_cm.value_or(-1),
              rep.naive_gt_hair_mean_cm.value_or(-1), rep.seconds_total);
  EXPECT_GT(rep.eps_before_cm, 0.1);
  EXPECT_LT(rep.eps_after_cm, 0.75 * rep.eps_before_cm);
  ASSERT_FALSE(rep.eps_per_iteration_cm.empty());
  EXPECT_EQ(live, rep.eps_per_iteration_cm);
  EXPECT_EQ(rep.energy_per_iteration.size(), rep.eps_per_iteration_cm.size());
  EXPECT_TRUE(rep.excluded_views.empty());
  EXPECT_EQ(stages, (std::vector<std::string>{"average", "register", "refine", "poisson",
                                              "evaluate", "baseline"}));
  std::set<std::string> timed;
  for (const auto& [stage, seconds] : rep.seconds_per_stage) {
    EXPECT_GE(seconds, 0);
    timed.insert(stage);
  }
  EXPECT_EQ(timed.size(), 6u);

  // One closed mesh, hair and body labelled, in the output frame (y up: the head on top).
  EXPECT_TRUE(closed(r.mesh));
  ASSERT_TRUE(r.mesh.has_labels());
  EXPECT_GT(r.mesh.count_label(RegionLabel::Hair), r.mesh.mesh.n_vertices() / 10);
  EXPECT_GT(r.mesh.count_label(RegionLabel::Body), r.mesh.mesh.n_vertices() / 10);
  double hair_y = 0, body_y = 0;
  for (const auto vh : r.mesh.mesh.vertices())
    (r.mesh.labels[vh.idx()] == static_cast<std::uint8_t>(RegionLabel::Hair) ? hair_y : body_y) +=
        r.mesh.mesh.point(vh)[1];
  EXPECT_GT(hair_y / r.mesh.count_label(RegionLabel::Hair),
            body_y / r.mesh.count_label(RegionLabel::Body));

  // Against the truth: centimetre-level, and better than the baseline where the hair is.
  ASSERT_TRUE(rep.gt_mean_cm && rep.gt_p95_cm && rep.gt_hair_mean_cm && rep.naive_gt_hair_mean_cm);
  EXPECT_LT(*rep.gt_mean_cm, 2.0);
  EXPECT_LT(*rep.gt_hair_mean_cm, *rep.naive_gt_hair_mean_cm);
  ASSERT_EQ(r.views.size(), 4u);
  ASSERT_EQ(r.refined.size(), 4u);
  ASSERT_EQ(r.final_poses.size(), 4u);
  EXPECT_EQ(r.refined[1].points.size(), r.views[1].points.size());
}

TEST(ScanPipeline, AViewThatCannotBeRegisteredIsLeftOutAndReported) {
  TofCapture c = capture();
  // The last view becomes a smooth but unrelated surface: a tilted wall 1.1-1.4 m away.
  TofView& bad = c.views[3];
  const int w = bad.intrinsics.width, h = bad.intrinsics.height;
  for (TofFrame& f : bad.frames)
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * w + u;
        f.depth_m[i] = 1.1f + 0.3f * u / w + 0.002f * std::sin(0.7f * v);
        f.amplitude[i] = 0.5f;
      }
  ScanOptions o = options();
  o.baseline = false;
  o.max_refine_iterations = 2;
  const ScanResult r = run_scan(c, o);
  ASSERT_EQ(r.report.excluded_views, std::vector<int>{3});
  EXPECT_EQ(r.registered[3], 0);
  ASSERT_FALSE(r.report.warnings.empty());
  EXPECT_NE(r.report.warnings.front().find(c.views[3].name), std::string::npos);
  EXPECT_TRUE(closed(r.mesh));
}

TEST(ScanPipeline, BadInputAndCancel) {
  TofCapture one = capture();
  one.views.resize(1);
  EXPECT_THROW(run_scan(one, options()), std::invalid_argument);

  TofCapture empty = capture();
  for (TofFrame& f : empty.views[1].frames) std::fill(f.depth_m.begin(), f.depth_m.end(), 0.f);
  try {
    run_scan(empty, options());
    FAIL() << "a view without foreground was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(empty.views[1].name), std::string::npos) << e.what();
  }

  std::atomic<bool> cancel{true};
  ScanProgress p;
  p.cancel = &cancel;
  EXPECT_THROW(run_scan(capture(), options(), &p), ScanCancelled);

  ScanOptions missing = options();
  missing.poisson_helper = "/nonexistent/strand-studio-poisson";
  missing.max_refine_iterations = 1;
  try {
    run_scan(capture(), missing);
    FAIL() << "a missing Poisson helper was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/strand-studio-poisson"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace ss::scan
