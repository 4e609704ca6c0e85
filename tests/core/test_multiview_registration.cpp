#include "core/scan/hair_region.hpp"
#include "core/scan/multiview_registration.hpp"
#include "core/scan/temporal_average.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

#include "core/scan_synthetic.hpp"

namespace {

using ss::scan::ViewMesh;

struct Scan {
  std::vector<ViewMesh> meshes;
  std::vector<Eigen::Isometry3d> truth;
};

Scan eight_turns(double step, unsigned seed) {
  const auto k = ss::test::sr4000();
  const auto body = ss::test::default_body();
  Scan s;
  for (int v = 0; v < 8; ++v) {
    const auto truth = ss::test::render_truth(body, k, v * step);
    ViewMesh m = ss::scan::average_view_mesh(ss::test::make_view(truth, k, 25, seed + v));
    ss::scan::label_hair_region(m);
    s.meshes.push_back(std::move(m));
    s.truth.push_back(truth.camera_to_common);
  }
  return s;
}

// Rotation (degrees) and largest vertex displacement (metres) of a pose against the truth.
std::pair<double, double> error(const ViewMesh& m, const Eigen::Isometry3d& got,
                                const Eigen::Isometry3d& truth) {
  const double deg =
      Eigen::AngleAxisd(got.linear() * truth.linear().transpose()).angle() * 180 / M_PI;
  double d = 0;
  for (const auto& p : m.points)
    d = std::max(d, (got * p.cast<double>() - truth * p.cast<double>()).norm());
  return {deg, d};
}

TEST(MultiviewRegistration, RecoversEightTurns) {
  // 47 degrees per view while the registration assumes 45: the guess is only roughly right.
  const double step = 47 * M_PI / 180;
  const Scan s = eight_turns(step, 100);
  const auto start = std::chrono::steady_clock::now();
  const auto result = ss::scan::register_views(s.meshes);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(result.unregistered.empty());
  ASSERT_EQ(result.camera_to_common.size(), 8u);
  double worst_deg = 0, worst_m = 0;
  for (int v = 0; v < 8; ++v) {
    EXPECT_EQ(result.registered[v], 1);
    const auto [deg, m] = error(s.meshes[v], result.camera_to_common[v], s.truth[v]);
    worst_deg = std::max(worst_deg, deg);
    worst_m = std::max(worst_m, m);
  }
  std::printf("8 views registered in %.3f s: worst %.3f deg, %.2f mm; %d global iterations\n",
              seconds, worst_deg, worst_m * 1e3, result.global_iterations);
  EXPECT_LT(worst_deg, 0.5);
  EXPECT_LT(worst_m, 0.005);
  EXPECT_EQ(result.pairwise.size(), 7u);
  // The loop closure 7 -> 0 is among the global links.
  bool loop = false;
  for (const auto& p : result.global) {
    loop = loop || (p.source == 7 && p.target == 0);
    EXPECT_LT(p.rms, 0.003) << p.source << "->" << p.target;
  }
  EXPECT_TRUE(loop);

  // Epsilon: small at the recovered poses, large at the turntable guess without ICP.
  const double eps = ss::scan::correspondence_epsilon(s.meshes, result.camera_to_common);
  std::vector<Eigen::Isometry3d> rough = s.truth;
  for (int v = 1; v < 8; ++v)
    rough[v] = rough[v] * Eigen::Isometry3d(Eigen::AngleAxisd(0.05 * v, Eigen::Vector3d::UnitY()));
  const double eps_rough = ss::scan::correspondence_epsilon(s.meshes, rough);
  std::printf("epsilon %.2f mm registered, %.2f mm perturbed\n", eps * 1e3, eps_rough * 1e3);
  EXPECT_GT(eps, 0.0);
  EXPECT_LT(eps, 0.006);
  EXPECT_GT(eps_rough, 2 * eps);
}

TEST(MultiviewRegistration, TurnSignIsFoundOrImposed) {
  const Scan s = eight_turns(-M_PI / 4, 200);
  ss::scan::MultiviewOptions options;
  options.global_iterations = 3;
  const auto both = ss::scan::register_views(s.meshes, options);
  EXPECT_TRUE(both.unregistered.empty());
  for (int v = 0; v < 8; ++v) {
    const auto [deg, m] = error(s.meshes[v], both.camera_to_common[v], s.truth[v]);
    EXPECT_LT(deg, 0.5) << v;
    EXPECT_LT(m, 0.005) << v;
  }
  options.turn_sign = -1;
  const auto imposed = ss::scan::register_views(s.meshes, options);
  EXPECT_TRUE(imposed.unregistered.empty());
}

TEST(MultiviewRegistration, GarbageViewIsReportedAndLeftOut) {
  Scan s = eight_turns(M_PI / 4, 300);
  // View 3 sees something else entirely: a wavy sheet far from the body's shape.
  ViewMesh garbage = s.meshes[3];
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> uni(-0.04f, 0.04f);
  for (std::size_t i = 0; i < garbage.size(); ++i) {
    auto& p = garbage.points[i];
    p = Eigen::Vector3f(p.x(), p.y(), 1.0f + 0.05f * std::sin(40 * p.x()) + uni(rng));
    garbage.hair[i] = 0;
  }
  s.meshes[3] = garbage;
  const auto result = ss::scan::register_views(s.meshes);
  ASSERT_EQ(result.unregistered.size(), 1u);
  EXPECT_EQ(result.unregistered[0].view, 3);
  EXPECT_FALSE(result.unregistered[0].reason.empty());
  std::printf("view 3 left out: %s\n", result.unregistered[0].reason.c_str());
  EXPECT_EQ(result.registered[3], 0);
  for (const auto& p : result.global) {
    EXPECT_NE(p.source, 3);
    EXPECT_NE(p.target, 3);
  }
  for (int v : {1, 2, 4, 5, 6, 7}) {
    EXPECT_EQ(result.registered[v], 1) << v;
    const auto [deg, m] = error(s.meshes[v], result.camera_to_common[v], s.truth[v]);
    EXPECT_LT(deg, 0.5) << v;
    EXPECT_LT(m, 0.005) << v;
  }
}

TEST(MultiviewRegistration, BadInputIsRejected) {
  EXPECT_THROW(ss::scan::register_views({}), std::invalid_argument);
  EXPECT_THROW(ss::scan::register_views({ViewMesh{}}), std::invalid_argument);
  EXPECT_THROW(ss::scan::correspondence_epsilon({ViewMesh{}}, {}), std::invalid_argument);
  EXPECT_EQ(
      ss::scan::correspondence_epsilon(
          {ViewMesh{}, ViewMesh{}}, {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()}),
      0.0);
}

}  // namespace
