// The fit's loss terms: values on known configurations and analytic gradients against central
// finite differences.
#include "core/fit/fit_synthetic.hpp"
#include "core/fit/fit_terms.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>

namespace ss::fit {
namespace {

struct Fixture {
  SyntheticFitScene scene;
  FitProblem problem;
  Points points;  // the truth with a small perturbation, 100 points per strand
  int L = 100;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    SyntheticFitSceneOptions o;
    o.strands = 40;
    o.views = 4;
    o.size = 80;
    x.scene = make_synthetic_fit_scene(o);
    FitProblemOptions po;
    po.hull_cell = 0.01f;
    po.depth_size = 40;
    x.problem = build_fit_problem(x.scene.views, x.scene.head, nullptr, po);
    std::mt19937 rng(5);
    std::normal_distribution<double> normal(0.0, 0.002);
    x.points = x.scene.truth.positions.cast<double>();
    for (Eigen::Index i = 0; i < x.points.rows(); ++i)
      if (i % x.L != 0)
        for (int a = 0; a < 3; ++a) x.points(i, a) += normal(rng);
    return x;
  }();
  return f;
}

using PointTerm = std::function<double(const Points&, double, Points*)>;

// Checks the gradient on every 37th coordinate of non-root points, relative to the largest
// gradient component so that tiny entries are compared in absolute terms.
void check_gradient(const PointTerm& term, const Points& at, int L, double h = 1e-7) {
  Points g = Points::Zero(at.rows(), 3);
  const double scale = 1.7;
  const double value = term(at, scale, &g);
  EXPECT_TRUE(std::isfinite(value));
  const double gmax = g.cwiseAbs().maxCoeff();
  ASSERT_GT(gmax, 0) << "the term has no gradient here";
  int checked = 0, nonzero = 0;
  for (Eigen::Index i = 0; i < at.size(); i += 37) {
    const Eigen::Index row = i / 3;
    if (row % L == 0) continue;
    Points a = at, b = at;
    a.data()[i] += h;
    b.data()[i] -= h;
    const double fd = scale * (term(a, 1, nullptr) - term(b, 1, nullptr)) / (2 * h);
    EXPECT_NEAR(g.data()[i], fd, 1e-4 * gmax + 1e-3 * std::abs(fd)) << "coordinate " << i;
    ++checked;
    nonzero += g.data()[i] != 0;
  }
  EXPECT_GT(checked, 50);
  EXPECT_GT(nonzero, 5);
}

TEST(FitTerms, OrientationGradient) {
  const Fixture& f = fixture();
  const VisibilityOptions vis;
  check_gradient([&](const Points& p, double s,
                     Points* g) { return orientation_term(f.problem, p, f.L, vis, s, g); },
                 f.points, f.L);
}

TEST(FitTerms, MaskGradient) {
  const Fixture& f = fixture();
  // Push the strands out of the silhouette so the mask term is active.
  Points p = f.points;
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    if (i % f.L != 0) p.row(i) += Eigen::RowVector3d(0.03, 0.05, -0.02) * ((i % f.L) / 99.0);
  check_gradient([&](const Points& q, double s,
                     Points* g) { return mask_term(f.problem, q, f.L, 0.01, {}, s, g); },
                 p, f.L);
}

TEST(FitTerms, ChamferGradient) {
  const Fixture& f = fixture();
  ASSERT_GT(f.problem.surface_samples.rows(), 100);
  check_gradient([&](const Points& p, double s,
                     Points* g) { return chamfer_term(f.problem, p, f.L, 0.01, s, g); },
                 f.points, f.L);
}

TEST(FitTerms, VolumeGradient) {
  const Fixture& f = fixture();
  Points p = f.points;
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    if (i % f.L != 0) p.row(i) += Eigen::RowVector3d(0.0, 0.08, 0.05) * ((i % f.L) / 99.0);
  check_gradient([&](const Points& q, double s,
                     Points* g) { return volume_term(f.problem, q, f.L, 0.01, s, g); },
                 p, f.L);
}

TEST(FitTerms, PriorGradients) {
  const Fixture& f = fixture();
  std::vector<Eigen::Matrix3d> frames(f.scene.truth.strand_count(), Eigen::Matrix3d::Identity());
  StrandParam param = param_from_strands(f.scene.truth, frames, f.L);
  std::mt19937 rng(9);
  std::normal_distribution<double> normal(0.0, 5e-4);
  for (Eigen::Index i = 0; i < param.offsets.size(); ++i) param.offsets.data()[i] += normal(rng);
  const std::vector<double> rest(param.strand_count(), 0.003);
  using OffsetTerm = std::function<double(const StrandParam&, double, Points*)>;
  for (const OffsetTerm& term : {OffsetTerm([&](const StrandParam&p, double s, Points*g) {
                                   return length_term(p, rest, s, g);
                                 }),
                                 OffsetTerm([&](const StrandParam&p, double s, Points*g) {
                                   return curvature_term(p, rest, s, g);
                                 })}) {
    Points g = Points::Zero(param.offsets.rows(), 3);
    term(param, 0.5, &g);
    const double gmax = g.cwiseAbs().maxCoeff();
    ASSERT_GT(gmax, 0);
    for (Eigen::Index i = 0; i < param.offsets.size(); i += 41) {
      StrandParam a = param, b = param;
      a.offsets.data()[i] += 1e-8;
      b.offsets.data()[i] -= 1e-8;
      const double fd = 0.5 * (term(a, 1, nullptr) - term(b, 1, nullptr)) / 2e-8;
      EXPECT_NEAR(g.data()[i], fd, 1e-4 * gmax) << i;
    }
  }
}

TEST(FitTerms, ValuesOnKnownConfigurations) {
  const Fixture& f = fixture();
  const Points truth = f.scene.truth.positions.cast<double>();
  // The truth agrees with maps rendered from it far better than a rotated copy does.
  const VisibilityOptions vis;
  const double o_truth = orientation_term(f.problem, truth, f.L, vis, 1, nullptr);
  Points sideways = truth;
  for (Eigen::Index s = 0; s < truth.rows() / f.L; ++s)
    for (int l = 1; l < f.L; ++l) {
      const Eigen::RowVector3d root = truth.row(s * f.L);
      const Eigen::RowVector3d d = truth.row(s * f.L + l) - root;
      sideways.row(s * f.L + l) = root + Eigen::RowVector3d(d.y(), -d.x(), d.z());
    }
  const double o_side = orientation_term(f.problem, sideways, f.L, vis, 1, nullptr);
  EXPECT_GT(o_truth, 0);
  EXPECT_LT(o_truth, 0.5 * o_side);
  // The truth lies almost inside its own silhouettes and hull.
  EXPECT_LT(mask_term(f.problem, truth, f.L, 0.01, {}, 1, nullptr), 0.05);
  EXPECT_LT(volume_term(f.problem, truth, f.L, 0.01, 1, nullptr), 0.05);
  EXPECT_GT(volume_term(f.problem, sideways, f.L, 0.01, 1, nullptr),
            volume_term(f.problem, truth, f.L, 0.01, 1, nullptr));
  // Chamfer: a single point at a sample gives exactly the distances of the others.
  FitProblem tiny;
  tiny.surface_samples.resize(2, 3);
  tiny.surface_samples << 0, 0, 0, 0.03, 0, 0;
  Points two(2, 3);
  two << 5, 5, 5, 0.01, 0, 0;
  EXPECT_NEAR(chamfer_term(tiny, two, 2, 0.01, 1, nullptr), (1.0 + 4.0) / 2, 1e-9);
  // Lengths at rest cost nothing; a straight strand has no curvature.
  StrandParam straight;
  straight.points = 4;
  straight.roots = Points::Zero(1, 3);
  straight.frames = {Eigen::Matrix3d::Identity()};
  straight.offsets = Points::Zero(3, 3);
  straight.offsets.col(1).setConstant(-0.003);
  EXPECT_NEAR(length_term(straight, {0.003}, 1, nullptr), 0, 1e-12);
  EXPECT_NEAR(curvature_term(straight, {0.003}, 1, nullptr), 0, 1e-12);
  straight.offsets(1, 1) = -0.006;
  EXPECT_NEAR(length_term(straight, {0.003}, 1, nullptr), 1.0 / 3, 1e-12);
}

TEST(FitTerms, OrientationUsesThePiPeriodicDistance) {
  // One view looking down -z at two points: the projected direction is exactly known.
  FitProblem p;
  FitView v;
  v.camera.width = v.camera.height = v.width = v.height = 9;
  v.camera.fx = v.camera.fy = 9;
  v.camera.cx = v.camera.cy = 4.5;
  v.translation = Eigen::Vector3d(0, 0, 1);
  v.depth_width = v.depth_height = 1;
  v.depth_step = 9;
  v.depth = {std::numeric_limits<float>::infinity()};
  v.weight.assign(81, 1.0f);
  v.mask_distance.assign(81, 0.0f);
  const double map = 170 * std::numbers::pi / 180;  // 170°: 20° from a vertical strand
  v.angle.assign(81, static_cast<float>(map));
  p.views = {v};
  Points two(2, 3);
  two << 0, -0.1, 0, 0, 0.1, 0;  // vertical in the image: angle 0
  EXPECT_NEAR(orientation_term(p, two, 2, {}, 1, nullptr), 10 * std::numbers::pi / 180, 1e-6);
  two << 0, 0.1, 0, 0, -0.1, 0;  // the reverse direction is the same orientation
  EXPECT_NEAR(orientation_term(p, two, 2, {}, 1, nullptr), 10 * std::numbers::pi / 180, 1e-6);
}

TEST(FitTerms, RejectsPointsThatAreNotWholeStrands) {
  const Fixture& f = fixture();
  Points odd(7, 3);
  odd.setZero();
  EXPECT_THROW(orientation_term(f.problem, odd, 3, {}, 1, nullptr), std::invalid_argument);
  EXPECT_THROW(chamfer_term(f.problem, odd, 2, 0.01, 1, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace ss::fit
