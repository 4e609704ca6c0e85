#include "core/scan/detail_energy.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace {

using ss::scan::Correspondence;
using ss::scan::DetailEnergyOptions;
using ss::scan::DetailEnergyResult;
using ss::scan::DetailEnergySolver;
using ss::scan::SpringRest;
using ss::scan::ViewCorrespondences;
using ss::scan::ViewMesh;
using Points = std::vector<std::vector<Eigen::Vector3f>>;

// A triangulated w x h grid (two triangles per cell) whose vertex (c, r) sits at surface(c, r).
ViewMesh grid_mesh(int w, int h, const std::function<Eigen::Vector3f(int, int)>& surface) {
  ViewMesh mesh;
  mesh.width = w;
  mesh.height = h;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      mesh.points.push_back(surface(c, r));
      mesh.normals.emplace_back(0, 0, -1);
      mesh.pixel.push_back(r * w + c);
      mesh.hair.push_back(0);
    }
  for (int r = 0; r + 1 < h; ++r)
    for (int c = 0; c + 1 < w; ++c) {
      const int a = r * w + c;
      mesh.triangles.push_back({a, a + 1, a + w});
      mesh.triangles.push_back({a + 1, a + w + 1, a + w});
    }
  return mesh;
}

// Uniform Laplacian coordinates of a grid mesh's points (eq. 2), computed independently of the
// solver from the grid's own neighbourhood (the 6-neighbour ring of the triangulation above).
std::vector<Eigen::Vector3d> grid_laplacian(const std::vector<Eigen::Vector3f>& p, int w, int h) {
  std::vector<Eigen::Vector3d> delta(p.size(), Eigen::Vector3d::Zero());
  const int dc[6] = {1, -1, 0, 0, -1, 1}, dr[6] = {0, 0, 1, -1, 1, -1};
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int d = 0;
      for (int k = 0; k < 6; ++k) {
        const int cc = c + dc[k], rr = r + dr[k];
        if (cc < 0 || rr < 0 || cc >= w || rr >= h) continue;
        sum += p[rr * w + cc].cast<double>();
        ++d;
      }
      delta[r * w + c] = p[r * w + c].cast<double>() - sum / d;
    }
  return delta;
}

// Bumps of 2 mm on a 1 cm grid, six cells per wavelength.
float bump(int c, int r) {
  return 0.002f * std::sin(2.0f * float(M_PI) * c / 6.0f) * std::sin(2.0f * float(M_PI) * r / 6.0f);
}

std::vector<Eigen::Isometry3d> identities(int n) {
  return std::vector<Eigen::Isometry3d>(n, Eigen::Isometry3d::Identity());
}

double max_move(const Points& a, const Points& b) {
  double m = 0;
  for (std::size_t v = 0; v < a.size(); ++v)
    for (std::size_t i = 0; i < a[v].size(); ++i)
      m = std::max(m, double((a[v][i] - b[v][i]).norm()));
  return m;
}

// A bumpy 50 x 50 sheet is pulled, with the seed's first weights, towards a partner whose
// midpoints form the same sheet bent around a cylinder of radius 0.3 m but without the bumps
// (the partner kept the low frequencies and lost the detail). The result must follow the bend
// and keep the bumps: its Laplacian coordinates match those of the bent bumpy sheet far better
// than the midpoints' do.
TEST(DetailEnergy, FollowsSmoothBendAndKeepsDetail) {
  const int w = 50, h = 50;
  const float spacing = 0.01f, radius = 0.3f, xc = 0.245f;
  auto bend = [&](float x, float y, float offset) {
    const float theta = (x - xc) / radius;
    const Eigen::Vector3f base(xc + radius * std::sin(theta), y, radius * (1 - std::cos(theta)));
    return Eigen::Vector3f(base + offset * Eigen::Vector3f(-std::sin(theta), 0, std::cos(theta)));
  };
  const ViewMesh flat = grid_mesh(
      w, h, [&](int c, int r) { return Eigen::Vector3f(c * spacing, r * spacing, bump(c, r)); });
  const ViewMesh truth =
      grid_mesh(w, h, [&](int c, int r) { return bend(c * spacing, r * spacing, bump(c, r)); });
  // The partner sits so that every midpoint is on the smooth bent sheet.
  const ViewMesh partner = grid_mesh(w, h, [&](int c, int r) {
    return Eigen::Vector3f(2 * bend(c * spacing, r * spacing, 0) - flat.points[r * w + c]);
  });
  ViewCorrespondences pairs{0, 1, {}};
  for (int i = 0; i < w * h; ++i) pairs.pairs.push_back({i, i, 0});

  DetailEnergyOptions options;
  options.local_iterations = 8;
  DetailEnergySolver solver({flat, partner}, options);
  const DetailEnergyResult result = solver.solve(identities(2), {pairs}, 0.01, 0.0);
  const std::vector<Eigen::Vector3f>& x = result.points[0];

  const auto lx = grid_laplacian(x, w, h);
  const auto lt = grid_laplacian(truth.points, w, h);
  std::vector<Eigen::Vector3f> midpoints(w * h);
  for (int i = 0; i < w * h; ++i) midpoints[i] = 0.5f * (flat.points[i] + partner.points[i]);
  const auto lm = grid_laplacian(midpoints, w, h);
  double err_result = 0, err_midpoints = 0, pos_result = 0, pos_start = 0;
  int count = 0;
  for (int r = 3; r < h - 3; ++r)
    for (int c = 3; c < w - 3; ++c) {
      const int i = r * w + c;
      err_result += (lx[i] - lt[i]).norm();
      err_midpoints += (lm[i] - lt[i]).norm();
      pos_result += (x[i] - truth.points[i]).norm();
      pos_start += (flat.points[i] - truth.points[i]).norm();
      ++count;
    }
  err_result /= count;
  err_midpoints /= count;
  pos_result /= count;
  pos_start /= count;
  RecordProperty("laplacian_error_result_m", std::to_string(err_result));
  RecordProperty("laplacian_error_projection_m", std::to_string(err_midpoints));
  RecordProperty("position_error_m", std::to_string(pos_result));
  // The bend moves the sheet by centimetres; the result follows it to a fraction of the bumps.
  EXPECT_GT(pos_start, 0.02);
  EXPECT_LT(pos_result, 0.0008);
  EXPECT_LT(err_result, 0.2 * err_midpoints);
  EXPECT_LT(result.after.total, result.before.total);
}

// Two overlapping views of one dome, each with its own smooth bias along its viewing direction
// (seed §5) and noise, the second in a camera frame turned by 30 degrees.
struct TwoViews {
  std::vector<ViewMesh> views;
  std::vector<Eigen::Isometry3d> poses;
  std::vector<ViewCorrespondences> pairs;
};

TwoViews two_noisy_views() {
  const int w = 40, h = 40, shift = 20;
  auto dome = [](int c, int r) {
    const float x = c * 0.01f, y = r * 0.01f;
    return Eigen::Vector3f(
        x, y, 0.1f - 0.5f * ((x - 0.3f) * (x - 0.3f) + (y - 0.2f) * (y - 0.2f)) + bump(c, r));
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> noise(-0.0008f, 0.0008f);
  TwoViews t;
  Eigen::Isometry3d pose1 = Eigen::Isometry3d::Identity();
  pose1.linear() = Eigen::AngleAxisd(0.52, Eigen::Vector3d::UnitY()).toRotationMatrix();
  pose1.translation() = Eigen::Vector3d(0.05, -0.02, 0.1);
  t.poses = {Eigen::Isometry3d::Identity(), pose1};
  for (int v = 0; v < 2; ++v) {
    const float sign = v == 0 ? 1.0f : -1.0f;
    ViewMesh mesh = grid_mesh(w, h, [&](int c, int r) {
      const int cc = c + v * shift;
      Eigen::Vector3f p = dome(cc, r);
      p.z() += sign * (0.004f + 0.002f * std::cos(0.05f * cc)) + noise(rng);
      return p;
    });
    const Eigen::Isometry3f common_to_camera = t.poses[v].inverse().cast<float>();
    for (auto& p : mesh.points) p = common_to_camera * p;
    t.views.push_back(std::move(mesh));
  }
  ViewCorrespondences a{0, 1, {}}, b{1, 0, {}};
  for (int r = 0; r < h; ++r)
    for (int c = shift; c < w; ++c) {
      a.pairs.push_back({r * w + c, r * w + c - shift, 0});
      b.pairs.push_back({r * w + c - shift, r * w + c, 0});
    }
  t.pairs = {a, b};
  return t;
}

TEST(DetailEnergy, NoisyOverlappingViewsGetCloser) {
  const TwoViews t = two_noisy_views();
  DetailEnergySolver solver(t.views);
  const DetailEnergyResult result = solver.solve(t.poses, t.pairs, 1.0, 0.0);
  RecordProperty("eps_before_m", std::to_string(result.mean_distance_before));
  RecordProperty("eps_after_m", std::to_string(result.mean_distance_after));
  EXPECT_GT(result.mean_distance_before, 0.004);
  EXPECT_LT(result.mean_distance_after, 0.25 * result.mean_distance_before);
  EXPECT_LT(result.after.total, result.before.total);
  EXPECT_NEAR(result.mean_distance_before,
              ss::scan::mean_correspondence_distance({t.views[0].points, t.views[1].points},
                                                     t.poses, t.pairs),
              1e-9);
}

// The seed's schedule from (0.01, 1) to (1, 0), each step from the last one's points: every
// step lowers its energy, with either spring form; with springs that keep their rest length ε
// never rises, with eq. 6's zero-length springs the early steps contract the views apart.
TEST(DetailEnergy, ScheduleLowersEnergyAndDistance) {
  const TwoViews t = two_noisy_views();
  for (SpringRest rest : {SpringRest::Initial, SpringRest::Zero}) {
    DetailEnergyOptions options;
    options.spring_rest = rest;
    DetailEnergySolver solver(t.views, options);
    Points current = {t.views[0].points, t.views[1].points};
    double eps = ss::scan::mean_correspondence_distance(current, t.poses, t.pairs);
    const double eps_start = eps;
    std::string trace;
    const int n = 5;
    for (int k = 0; k < n; ++k) {
      const auto weights = ss::scan::detail_energy_schedule(k, n);
      const DetailEnergyResult r =
          solver.solve(current, t.poses, t.pairs, weights.alpha, weights.beta);
      EXPECT_LE(r.after.total, r.before.total) << "step " << k;
      if (rest == SpringRest::Initial) {
        EXPECT_LE(r.mean_distance_after, eps + 1e-9) << "step " << k;
      }
      eps = r.mean_distance_after;
      trace += ' ';
      trace += std::to_string(eps);
      current = r.points;
    }
    RecordProperty(rest == SpringRest::Initial ? "eps_initial_rest_m" : "eps_zero_rest_m", trace);
    std::printf("schedule, %s springs: eps %.5f ->%s\n",
                rest == SpringRest::Initial ? "initial-rest" : "zero-rest", eps_start,
                trace.c_str());
    if (rest == SpringRest::Initial) {
      EXPECT_LT(eps, 0.3 * eps_start);
    }
  }
}

TEST(DetailEnergy, ZeroAlphaLeavesTheMeshUnchanged) {
  const TwoViews t = two_noisy_views();
  const Points start = {t.views[0].points, t.views[1].points};
  {
    DetailEnergySolver solver(t.views);
    const DetailEnergyResult r = solver.solve(t.poses, t.pairs, 0.0, 0.0);
    EXPECT_LT(max_move(r.points, start), 1e-6);
    EXPECT_NEAR(r.after.local_feature, 0.0, 1e-12);
  }
  {
    DetailEnergySolver solver(t.views);  // springs that keep their rest length
    const DetailEnergyResult r = solver.solve(t.poses, t.pairs, 0.0, 1.0);
    EXPECT_LT(max_move(r.points, start), 1e-6);
  }
  {
    // Eq. 6 as written pulls every edge shorter; with nothing holding the mesh it contracts.
    DetailEnergyOptions options;
    options.spring_rest = SpringRest::Zero;
    DetailEnergySolver solver(t.views, options);
    const DetailEnergyResult r = solver.solve(t.poses, t.pairs, 0.0, 1.0);
    EXPECT_LT(r.after.spring, 0.5 * r.before.spring);
  }
}

TEST(DetailEnergy, RefactorsOnlyWhenWeightsChange) {
  const TwoViews t = two_noisy_views();
  DetailEnergySolver solver(t.views);
  EXPECT_TRUE(solver.solve(t.poses, t.pairs, 0.5, 0.5).refactored);
  const DetailEnergyResult again = solver.solve(t.poses, t.pairs, 0.5, 0.5);
  EXPECT_FALSE(again.refactored);
  EXPECT_GE(again.solves, 1);
  EXPECT_TRUE(solver.solve(t.poses, t.pairs, 0.6, 0.5).refactored);
  EXPECT_TRUE(solver.solve(t.poses, {t.pairs[0]}, 0.6, 0.5).refactored);
}

TEST(DetailEnergy, Schedule) {
  const auto first = ss::scan::detail_energy_schedule(0, 6);
  const auto last = ss::scan::detail_energy_schedule(5, 6);
  EXPECT_DOUBLE_EQ(first.alpha, 0.01);
  EXPECT_DOUBLE_EQ(first.beta, 1.0);
  EXPECT_DOUBLE_EQ(last.alpha, 1.0);
  EXPECT_DOUBLE_EQ(last.beta, 0.0);
  double ratio = 0;
  for (int k = 1; k < 6; ++k) {
    const auto a = ss::scan::detail_energy_schedule(k - 1, 6);
    const auto b = ss::scan::detail_energy_schedule(k, 6);
    EXPECT_GT(b.alpha, a.alpha);
    EXPECT_LT(b.beta, a.beta);
    if (k > 1) {
      EXPECT_NEAR(b.alpha / a.alpha, ratio, 1e-12);
    }
    ratio = b.alpha / a.alpha;
  }
  EXPECT_DOUBLE_EQ(ss::scan::detail_energy_schedule(0, 1).alpha, 0.01);
  EXPECT_THROW(ss::scan::detail_energy_schedule(6, 6), std::invalid_argument);
  EXPECT_THROW(ss::scan::detail_energy_schedule(-1, 6), std::invalid_argument);
  EXPECT_THROW(ss::scan::detail_energy_schedule(0, 0), std::invalid_argument);
}

TEST(DetailEnergy, RejectsBadInput) {
  const TwoViews t = two_noisy_views();
  EXPECT_THROW(DetailEnergySolver(std::vector<ViewMesh>{}), std::invalid_argument);
  {
    auto views = t.views;
    views[1].points[17].y() = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THROW(DetailEnergySolver{views}, std::invalid_argument);
  }
  {
    auto views = t.views;
    views[0].triangles[3][1] = int(views[0].points.size());
    EXPECT_THROW(DetailEnergySolver{views}, std::invalid_argument);
  }
  DetailEnergySolver solver(t.views);
  EXPECT_THROW(solver.solve(identities(1), t.pairs, 1, 0), std::invalid_argument);
  Points current = {t.views[0].points, t.views[1].points};
  current[0].pop_back();
  EXPECT_THROW(solver.solve(current, t.poses, t.pairs, 1, 0), std::invalid_argument);
  current = {t.views[0].points, t.views[1].points};
  current[1][5].x() = std::numeric_limits<float>::infinity();
  EXPECT_THROW(solver.solve(current, t.poses, t.pairs, 1, 0), std::invalid_argument);
  EXPECT_THROW(solver.solve(t.poses, t.pairs, std::nan(""), 0), std::invalid_argument);
  EXPECT_THROW(solver.solve(t.poses, t.pairs, 1, -1), std::invalid_argument);
  auto poses = t.poses;
  poses[1].matrix()(0, 0) = 2;  // a scale, not a rotation
  EXPECT_THROW(solver.solve(poses, t.pairs, 1, 0), std::invalid_argument);
  auto pairs = t.pairs;
  pairs[0].pairs[3].target = 100000;
  EXPECT_THROW(solver.solve(t.poses, pairs, 1, 0), std::invalid_argument);
  pairs = t.pairs;
  pairs[1].target_view = 1;
  EXPECT_THROW(solver.solve(t.poses, pairs, 1, 0), std::invalid_argument);
  pairs[1].target_view = 2;
  EXPECT_THROW(solver.solve(t.poses, pairs, 1, 0), std::invalid_argument);
}

// Eight views of 64 x 50 vertices (25,600 in all), each overlapping the next by a third.
TEST(DetailEnergy, TwentyFiveThousandVerticesSolveQuickly) {
  const int w = 64, h = 50, views = 8, shift = 43;
  std::vector<ViewMesh> meshes;
  std::vector<ViewCorrespondences> pairs;
  for (int v = 0; v < views; ++v) {
    meshes.push_back(grid_mesh(w, h, [&](int c, int r) {
      const int cc = c + v * shift;
      return Eigen::Vector3f(cc * 0.005f, r * 0.005f, bump(cc, r) + 0.001f * (v % 2));
    }));
    if (v == 0) continue;
    ViewCorrespondences a{v - 1, v, {}}, b{v, v - 1, {}};
    for (int r = 0; r < h; ++r)
      for (int c = shift; c < w; ++c) {
        a.pairs.push_back({r * w + c, r * w + c - shift, 0});
        b.pairs.push_back({r * w + c - shift, r * w + c, 0});
      }
    pairs.push_back(a);
    pairs.push_back(b);
  }
  const auto t0 = std::chrono::steady_clock::now();
  DetailEnergySolver solver(meshes);
  const auto t1 = std::chrono::steady_clock::now();
  const DetailEnergyResult r = solver.solve(identities(views), pairs, 0.01, 1.0);
  const auto t2 = std::chrono::steady_clock::now();
  const double setup = std::chrono::duration<double>(t1 - t0).count();
  const double step = std::chrono::duration<double>(t2 - t1).count();
  RecordProperty("setup_s", std::to_string(setup));
  RecordProperty("step_s", std::to_string(step));
  std::printf("25,600 vertices: setup %.3f s, step %.3f s (%d solves)\n", setup, step, r.solves);
  EXPECT_EQ(solver.vertex_count(), std::size_t(w * h * views));
  EXPECT_LT(r.mean_distance_after, r.mean_distance_before);
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
  EXPECT_LT(step, 1.0);
#endif
}

}  // namespace
