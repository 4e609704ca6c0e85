// The fit: Adam with the seed's schedule, progress and cancel, determinism, view batches, the
// PCA parametrisation, and a tiny synthetic fit that must beat its initialisation.
#include "core/fit/fit_init.hpp"
#include "core/fit/fit_solver.hpp"
#include "core/fit/fit_synthetic.hpp"
#include "core/metrics/strand_metrics.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <set>

namespace ss::fit {
namespace {

struct Fixture {
  SyntheticFitScene scene;
  FitProblem problem;
  StrandParam initial;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    SyntheticFitSceneOptions o;
    o.strands = 250;
    o.views = 8;
    o.size = 112;
    x.scene = make_synthetic_fit_scene(o);
    FitProblemOptions po;
    po.hull_cell = 0.006f;
    po.depth_size = 56;
    x.problem = build_fit_problem(x.scene.views, x.scene.head, nullptr, po);
    InitOptions io;
    io.strands = 250;
    io.length = 0.25f;
    x.initial = init_groom(x.scene.head, io);
    return x;
  }();
  return f;
}

double f_score(const StrandParam& p, const StrandSetData& truth) {
  const std::vector<PrfScore> s = strand_prf(param_to_strands(p), truth);
  return 100 * s[1].f;  // 3 mm / 30°
}

TEST(FitSolver, TinySyntheticFitBeatsItsInitialisation) {
  const Fixture& f = fixture();
  FitOptions o;
  o.iterations = 150;
  o.views_per_iteration = 4;
  const FitResult r = run_fit(f.problem, f.initial, o);
  ASSERT_EQ(r.history.size(), 150u);
  EXPECT_FALSE(r.cancelled);
  EXPECT_LT(r.final_terms.total, 0.2 * r.history.front().total);
  const double before = f_score(f.initial, f.scene.truth);
  const double after = f_score(r.param, f.scene.truth);
  std::printf("tiny fit: F(3 mm, 30°) %.1f -> %.1f, loss %.4g -> %.4g\n", before, after,
              r.history.front().total, r.final_terms.total);
  EXPECT_GT(after, before + 15.0);
  EXPECT_GT(after, 3 * before);
  // Roots never move.
  EXPECT_EQ(r.param.roots, f.initial.roots);
}

TEST(FitSolver, ScheduleProgressAndCancel) {
  const Fixture& f = fixture();
  FitOptions o;
  o.iterations = 10;
  o.snapshot_every = 4;
  o.views_per_iteration = 2;
  std::vector<double> rates;
  std::vector<int> snapshots;
  const FitResult r = run_fit(f.problem, f.initial, o, [&](const FitProgress& p) {
    rates.push_back(p.learning_rate);
    EXPECT_GE(p.seconds, 0);
    EXPECT_TRUE(std::isfinite(p.terms.total));
    if (p.strands) {
      snapshots.push_back(p.iteration);
      EXPECT_EQ(p.strands->strand_count(), f.initial.strand_count());
    }
    return true;
  });
  // MultiStep, γ = 0.5 at 40 %, 60 %, 80 % of the iterations.
  ASSERT_EQ(rates.size(), 10u);
  EXPECT_DOUBLE_EQ(rates[0], o.learning_rate);
  EXPECT_DOUBLE_EQ(rates[3], o.learning_rate);
  EXPECT_DOUBLE_EQ(rates[4], o.learning_rate / 2);
  EXPECT_DOUBLE_EQ(rates[6], o.learning_rate / 4);
  EXPECT_DOUBLE_EQ(rates[9], o.learning_rate / 8);
  EXPECT_EQ(snapshots, (std::vector<int>{4, 8, 10}));
  EXPECT_EQ(r.seconds.size(), 10u);

  // Cancel: returning false stops at once.
  o.iterations = 1000;
  int calls = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const FitResult c =
      run_fit(f.problem, f.initial, o, [&](const FitProgress&) { return ++calls < 3; });
  EXPECT_TRUE(c.cancelled);
  EXPECT_EQ(c.history.size(), 3u);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
}

TEST(FitSolver, CancelFlagStopsInsideAnIteration) {
  const Fixture& f = fixture();
  FitOptions o;
  o.iterations = 50;
  std::atomic<bool> cancel{false};
  o.cancel = &cancel;
  // Raised during iteration 3's callback: iteration 4 sees it before its first view, drops
  // its work and the result is the state after iteration 3.
  const FitResult c = run_fit(f.problem, f.initial, o, [&](const FitProgress& p) {
    if (p.iteration == 3) cancel = true;
    return true;
  });
  EXPECT_TRUE(c.cancelled);
  ASSERT_EQ(c.history.size(), 3u);
  EXPECT_DOUBLE_EQ(c.final_terms.total, c.history.back().total);
  FitOptions three = o;
  three.cancel = nullptr;
  three.iterations = 50;
  int calls = 0;
  const FitResult r =
      run_fit(f.problem, f.initial, three, [&](const FitProgress&) { return ++calls < 3; });
  EXPECT_EQ(c.param.offsets, r.param.offsets);

  // Raised before the start: nothing is done.
  const FitResult none = run_fit(f.problem, f.initial, o);
  EXPECT_TRUE(none.cancelled);
  EXPECT_TRUE(none.history.empty());
  EXPECT_EQ(none.param.offsets, f.initial.offsets);

  // The image terms skip every view once it is set.
  Points points;
  param_points(f.initial, &points);
  Points grad = Points::Zero(points.rows(), 3);
  EXPECT_EQ(orientation_term(f.problem, points, f.initial.points, {}, 1.0, &grad, {}, &cancel),
            0.0);
  EXPECT_EQ(mask_term(f.problem, points, f.initial.points, 0.01, {}, 1.0, &grad, {}, &cancel), 0.0);
  EXPECT_TRUE(grad.isZero());
}

TEST(FitSolver, DeterministicForAnyThreadCount) {
  const Fixture& f = fixture();
  FitOptions o;
  o.iterations = 5;
  o.views_per_iteration = 3;
  const FitResult a = run_fit(f.problem, f.initial, o);
  FitResult b;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    b = run_fit(f.problem, f.initial, o);
  }
  EXPECT_EQ(a.param.offsets, b.param.offsets);
  EXPECT_EQ(a.final_terms.total, b.final_terms.total);
}

TEST(FitSolver, ViewBatchesCycleThroughEveryView) {
  std::set<int> seen;
  for (int it = 0; it < 4; ++it)
    for (int v : iteration_views(32, 8, it)) seen.insert(v);
  EXPECT_EQ(seen.size(), 32u);
  EXPECT_TRUE(iteration_views(32, 0, 5).empty());
  EXPECT_TRUE(iteration_views(32, 32, 5).empty());
}

TEST(FitSolver, PcaParametrisationStaysInTheSubspace) {
  const Fixture& f = fixture();
  // A prior from another hairstyle (the wavy preset); identity frames, as only the subspace
  // matters here.
  SyntheticFitSceneOptions so;
  so.style = synthetic::HairPreset::Wavy;
  so.strands = 300;
  so.views = 1;
  so.size = 16;
  so.seed = 3;
  const SyntheticFitScene other = make_synthetic_fit_scene(so);
  const std::vector<Eigen::Matrix3d> frames(other.truth.strand_count(),
                                            Eigen::Matrix3d::Identity());
  const StrandPca pca = fit_strand_pca(param_from_strands(other.truth, frames, 100), 12);
  FitOptions o;
  o.iterations = 20;
  o.views_per_iteration = 2;
  o.prior = &pca;
  o.parametrisation = FitParametrisation::Pca;
  const FitResult r = run_fit(f.problem, f.initial, o);
  EXPECT_GT(r.final_terms.pca, 0);
  EXPECT_LT(r.final_terms.total, r.history.front().total);
  StrandParam projected = r.param;
  pca_decode(pca, pca_encode(pca, r.param), &projected);
  EXPECT_LT((projected.offsets - r.param.offsets).cwiseAbs().maxCoeff(), 1e-9);
  // As a regulariser only, the offsets leave the subspace.
  o.parametrisation = FitParametrisation::Offsets;
  const FitResult g = run_fit(f.problem, f.initial, o);
  EXPECT_GT(g.final_terms.pca, 0);
}

TEST(FitSolver, RejectsBadOptions) {
  const Fixture& f = fixture();
  FitOptions o;
  o.iterations = -1;
  EXPECT_THROW(run_fit(f.problem, f.initial, o), std::invalid_argument);
  o = {};
  o.learning_rate = 0;
  EXPECT_THROW(run_fit(f.problem, f.initial, o), std::invalid_argument);
  o = {};
  o.w_volume = -1;
  EXPECT_THROW(run_fit(f.problem, f.initial, o), std::invalid_argument);
  o = {};
  o.parametrisation = FitParametrisation::Pca;
  EXPECT_THROW(run_fit(f.problem, f.initial, o), std::invalid_argument);
  EXPECT_THROW(run_fit(f.problem, StrandParam{}, FitOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace ss::fit
