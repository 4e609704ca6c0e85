// The fit's loss terms: values on known configurations and analytic gradients against central
// finite differences.
#include "core/fit/fit_synthetic.hpp"
#include "core/fit/fit_terms.hpp"

#include <gtest/gtest.h>

#include <algorithm>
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

// The image terms as fit_terms.hpp defines them, point by point in double with std::atan2 and
// no tiles: what the vectorised pass must reproduce up to rounding.
double reference_orientation(const FitProblem& problem, const Points& points, int L, double tol,
                             double scale, Points* gradient) {
  const Eigen::Index S = points.rows() / L;
  const double norm = 1.0 / (static_cast<double>(S) * (L - 1));
  double total = 0;
  for (const FitView& view : problem.views) {
    const double fx = view.camera.fx, fy = view.camera.fy, cx = view.camera.cx, cy = view.camera.cy;
    for (Eigen::Index s = 0; s < S; ++s) {
      std::vector<Eigen::Vector3d> cam(L);
      std::vector<Eigen::Vector2d> uv(L);
      for (int l = 0; l < L; ++l) {
        cam[l] = view.rotation * points.row(s * L + l).transpose() + view.translation;
        uv[l] = {fx * cam[l].x() / cam[l].z() + cx, fy * cam[l].y() / cam[l].z() + cy};
      }
      for (int j = 0; j + 1 < L; ++j) {
        const Eigen::Vector3d &c0 = cam[j], &c1 = cam[j + 1];
        if (!(c0.z() > 1e-6) || !(c1.z() > 1e-6)) continue;
        const Eigen::Vector2d mid = 0.5 * (uv[j] + uv[j + 1]);
        if (!(mid.x() >= 0 && mid.y() >= 0 && mid.x() < view.width && mid.y() < view.height))
          continue;
        if (0.5 * (c0.z() + c1.z()) > view.depth_at(mid.x(), mid.y()) + tol) continue;
        const std::size_t pix =
            static_cast<std::size_t>(mid.y()) * view.width + static_cast<std::size_t>(mid.x());
        const double w = view.weight[pix];
        if (!(w > 0)) continue;
        const Eigen::Vector2d d = uv[j + 1] - uv[j];
        const double r2 = d.squaredNorm();
        if (!(r2 > 1e-12)) continue;
        double delta = std::atan2(d.x(), d.y()) - view.angle[pix];
        delta -= std::numbers::pi * std::round(delta / std::numbers::pi);
        total += w * std::abs(delta);
        if (!gradient) continue;
        const double g = scale * norm * w * (delta > 0 ? 1.0 : (delta < 0 ? -1.0 : 0.0));
        const Eigen::Vector2d gd = g * Eigen::Vector2d(d.y(), -d.x()) / r2;
        const auto point_grad = [&](const Eigen::Vector3d& c) {
          const double iz = 1.0 / c.z();
          const Eigen::Vector3d gc(gd.x() * fx * iz, gd.y() * fy * iz,
                                   -(gd.x() * fx * c.x() + gd.y() * fy * c.y()) * iz * iz);
          return Eigen::Vector3d(view.rotation.transpose() * gc);
        };
        gradient->row(s * L + j + 1) += point_grad(c1).transpose();
        gradient->row(s * L + j) -= point_grad(c0).transpose();
      }
    }
  }
  return norm * total;
}

double reference_mask(const FitProblem& problem, const Points& points, double length_scale,
                      double tol, double scale, Points* gradient) {
  const double norm = 1.0 / (static_cast<double>(points.rows()) * problem.views.size());
  double total = 0;
  for (const FitView& view : problem.views) {
    const double fx = view.camera.fx, fy = view.camera.fy;
    const double k = view.mask_depth / (fx * length_scale);
    for (Eigen::Index row = 0; row < points.rows(); ++row) {
      const Eigen::Vector3d c = view.rotation * points.row(row).transpose() + view.translation;
      if (!(c.z() > 1e-6)) continue;
      const double u = fx * c.x() / c.z() + view.camera.cx, v = fy * c.y() / c.z() + view.camera.cy;
      if (!(u >= 0 && v >= 0 && u < view.width && v < view.height)) continue;
      const std::vector<float>& field =
          c.z() <= view.depth_at(u, v) + tol ? view.mask_distance : view.silhouette_distance;
      const double x = std::clamp(u - 0.5, 0.0, view.width - 1.0);
      const double y = std::clamp(v - 0.5, 0.0, view.height - 1.0);
      const int x0 = std::min(static_cast<int>(x), std::max(view.width - 2, 0));
      const int y0 = std::min(static_cast<int>(y), std::max(view.height - 2, 0));
      const int x1 = std::min(x0 + 1, view.width - 1), y1 = std::min(y0 + 1, view.height - 1);
      const double ax = x - x0, ay = y - y0;
      const auto at = [&](int i, int j) -> double {
        return field[static_cast<std::size_t>(j) * view.width + i];
      };
      const double d00 = at(x0, y0), d10 = at(x1, y0), d01 = at(x0, y1), d11 = at(x1, y1);
      const double D = (1 - ay) * ((1 - ax) * d00 + ax * d10) + ay * ((1 - ax) * d01 + ax * d11);
      total += k * k * D * D;
      if (!gradient) continue;
      const double dDx = (u - 0.5 > 0 && u - 0.5 < view.width - 1.0)
                             ? (1 - ay) * (d10 - d00) + ay * (d11 - d01)
                             : 0.0;
      const double dDy = (v - 0.5 > 0 && v - 0.5 < view.height - 1.0)
                             ? (1 - ax) * (d01 - d00) + ax * (d11 - d10)
                             : 0.0;
      const double g = scale * norm * 2 * k * k * D;
      const double iz = 1.0 / c.z();
      const Eigen::Vector3d gc(g * dDx * fx * iz, g * dDy * fy * iz,
                               -g * (dDx * fx * c.x() + dDy * fy * c.y()) * iz * iz);
      gradient->row(row) += (view.rotation.transpose() * gc).transpose();
    }
  }
  return norm * total;
}

// Points that exercise every branch of the image terms: the fixture's strands, half of them
// pushed out of the silhouettes and some behind the head.
Points mixed_points(const Fixture& f) {
  Points p = f.points;
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    const Eigen::Index s = i / f.L;
    if (i % f.L == 0) continue;
    const double t = (i % f.L) / 99.0;
    if (s % 2) p.row(i) += Eigen::RowVector3d(0.03, 0.05, -0.02) * t;
    if (s % 5 == 0) p.row(i) += Eigen::RowVector3d(0.0, -0.06, 0.04) * t;
  }
  return p;
}

void expect_close(const Points& a, const Points& b, double rel) {
  const double scale = std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff());
  ASSERT_GT(scale, 0);
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), rel * scale);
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

TEST(FitTerms, ImageTermsMatchThePointByPointDefinition) {
  const Fixture& f = fixture();
  const Points mixed = mixed_points(f);
  const double tol = VisibilityOptions{}.tolerance;
  // The fixture's strands, and the same points cut into strands of lengths that leave partial
  // vectors at every SIMD width.
  for (const int L : {100, 9, 3, 2}) {
    const Points p = mixed.topRows(mixed.rows() / L * L);
    for (const SimdLevel level : {SimdLevel::Sse2, SimdLevel::Avx2, SimdLevel::Avx512}) {
      ImageTermRequest request;
      request.orientation_scale = 1.3;
      request.mask_scale = 0.7;
      request.simd = level;
      Points g = Points::Zero(p.rows(), 3), ref = g;
      const ImageTermValues v = image_terms(f.problem, p, L, 0.01, {}, request, &g);
      const double o_ref = reference_orientation(f.problem, p, L, tol, 1.3, &ref);
      const double m_ref = reference_mask(f.problem, p, 0.01, tol, 0.7, &ref);
      ASSERT_GT(o_ref, 0);
      ASSERT_GT(m_ref, 0);
      EXPECT_NEAR(v.orientation, o_ref, 1e-9 * o_ref) << L << " " << static_cast<int>(level);
      EXPECT_NEAR(v.mask, m_ref, 1e-9 * m_ref) << L << " " << static_cast<int>(level);
      expect_close(g, ref, 1e-9);
    }
  }
}

TEST(FitTerms, FusedImageTermsAgreeAtEverySimdLevel) {
  const Fixture& f = fixture();
  const Points p = mixed_points(f);
  Points separate = Points::Zero(p.rows(), 3);
  const double o = orientation_term(f.problem, p, f.L, {}, 2.0, &separate);
  const double m = mask_term(f.problem, p, f.L, 0.01, {}, 0.5, &separate);
  for (const SimdLevel level : {SimdLevel::Sse2, SimdLevel::Avx2, SimdLevel::Avx512}) {
    ImageTermRequest request;
    request.orientation_scale = 2.0;
    request.mask_scale = 0.5;
    request.simd = level;
    Points fused = Points::Zero(p.rows(), 3);
    const ImageTermValues v = image_terms(f.problem, p, f.L, 0.01, {}, request, &fused);
    EXPECT_NEAR(v.orientation, o, 1e-12 * o) << static_cast<int>(level);
    EXPECT_NEAR(v.mask, m, 1e-12 * m) << static_cast<int>(level);
    expect_close(fused, separate, 1e-12);
    // Without a gradient the values are the same.
    const ImageTermValues w = image_terms(f.problem, p, f.L, 0.01, {}, request, nullptr);
    EXPECT_EQ(w.orientation, v.orientation);
    EXPECT_EQ(w.mask, v.mask);
  }
  // Only what is asked for.
  ImageTermRequest only_mask;
  only_mask.orientation = false;
  const ImageTermValues v = image_terms(f.problem, p, f.L, 0.01, {}, only_mask, nullptr);
  EXPECT_EQ(v.orientation, 0.0);
  EXPECT_NEAR(v.mask, m, 1e-12 * m);
}

TEST(FitTerms, ViewIndexSummarisesThePlanes) {
  const Fixture& f = fixture();
  for (const FitView& view : f.problem.views) {
    const FitViewIndex& index = view.index;
    ASSERT_TRUE(index.matches(view));
    constexpr int T = FitViewIndex::kTile;
    std::size_t weighted = 0;
    for (int ty = 0; ty < index.tiles_y; ++ty)
      for (int tx = 0; tx < index.tiles_x; ++tx) {
        const FitViewTile& tile = index.tiles[static_cast<std::size_t>(ty) * index.tiles_x + tx];
        bool mask_zero = true, sil_zero = true, no_depth = true;
        for (int y = std::max(0, ty * T - 1); y <= std::min(view.height - 1, ty * T + T); ++y)
          for (int x = std::max(0, tx * T - 1); x <= std::min(view.width - 1, tx * T + T); ++x) {
            const std::size_t p = static_cast<std::size_t>(y) * view.width + x;
            mask_zero = mask_zero && view.mask_distance[p] == 0;
            sil_zero = sil_zero && view.silhouette_distance[p] == 0;
          }
        EXPECT_EQ((tile.flags & FitViewIndex::kMaskZero) != 0, mask_zero);
        EXPECT_EQ((tile.flags & FitViewIndex::kSilhouetteZero) != 0, sil_zero);
        std::uint32_t k = tile.first;
        for (int y = ty * T; y < std::min(view.height, ty * T + T); ++y)
          for (int x = tx * T; x < std::min(view.width, tx * T + T); ++x) {
            no_depth = no_depth && std::isinf(view.depth_at(x + 0.5, y + 0.5));
            const std::size_t p = static_cast<std::size_t>(y) * view.width + x;
            const bool bit = (tile.weighted >> ((y - ty * T) * T + (x - tx * T))) & 1;
            ASSERT_EQ(bit, view.weight[p] > 0);
            if (!bit) continue;
            ++weighted;
            const OrientationSample& s = index.samples[k++];
            EXPECT_EQ(s.weight, view.weight[p]);
            EXPECT_NEAR(s.sin_angle, std::sin(view.angle[p]), 1e-7);
            EXPECT_NEAR(s.cos_angle, std::cos(view.angle[p]), 1e-7);
          }
        EXPECT_EQ((tile.flags & FitViewIndex::kNoDepth) != 0, no_depth);
      }
    EXPECT_EQ(weighted, index.samples.size());
    EXPECT_GT(weighted, 0u);
    // The summed-area tables count, over any rectangle of tiles, the tiles with a weighted
    // pixel and those where a mask read may be non-zero.
    const auto counted = [&](int x0, int y0, int x1, int y1, bool mask) {
      std::uint32_t n = 0;
      for (int ty = y0; ty <= y1; ++ty)
        for (int tx = x0; tx <= x1; ++tx) {
          const FitViewTile& t = index.tiles[static_cast<std::size_t>(ty) * index.tiles_x + tx];
          constexpr std::uint32_t both = FitViewIndex::kMaskZero | FitViewIndex::kSilhouetteZero;
          n += mask ? (t.flags & both) != both : t.weighted != 0;
        }
      return n;
    };
    for (int r = 0; r < 40; ++r) {
      const int x0 = (r * 37) % index.tiles_x, y0 = (r * 53) % index.tiles_y;
      const int x1 = std::min(index.tiles_x - 1, x0 + r % 7),
                y1 = std::min(index.tiles_y - 1, y0 + r % 5);
      EXPECT_EQ(FitViewIndex::count(index.mask_open_sums.data(), index.tiles_x, x0, y0, x1, y1),
                counted(x0, y0, x1, y1, true));
      EXPECT_EQ(FitViewIndex::count(index.weighted_sums.data(), index.tiles_x, x0, y0, x1, y1),
                counted(x0, y0, x1, y1, false));
      std::uint32_t silhouette_open = 0;
      for (int ty = y0; ty <= y1; ++ty)
        for (int tx = x0; tx <= x1; ++tx)
          silhouette_open += (index.tiles[static_cast<std::size_t>(ty) * index.tiles_x + tx].flags &
                              FitViewIndex::kSilhouetteZero) == 0;
      EXPECT_EQ(
          FitViewIndex::count(index.silhouette_open_sums.data(), index.tiles_x, x0, y0, x1, y1),
          silhouette_open);
    }
    // Each depth block holds the largest depth seen at its pixels.
    constexpr int B = FitViewIndex::kDepthBlock;
    ASSERT_EQ(index.block_max_depth.size(),
              static_cast<std::size_t>(index.blocks_x) * index.blocks_y);
    for (int by = 0; by < index.blocks_y; ++by)
      for (int bx = 0; bx < index.blocks_x; ++bx) {
        float deepest = -std::numeric_limits<float>::infinity();
        for (int y = by * B; y < std::min(view.height, by * B + B); ++y)
          for (int x = bx * B; x < std::min(view.width, bx * B + B); ++x)
            deepest = std::max(deepest, view.depth_at(x + 0.5, y + 0.5));
        EXPECT_EQ(index.block_max_depth[static_cast<std::size_t>(by) * index.blocks_x + bx],
                  deepest);
      }
  }
  // A view whose planes do not have its size is refused by name.
  FitProblem p;
  p.views = {f.problem.views[0]};
  p.views[0].silhouette_distance.pop_back();
  p.views[0].index = {};
  EXPECT_THROW(mask_term(p, f.points, f.L, 0.01, {}, 1, nullptr), std::invalid_argument);
  EXPECT_NO_THROW(orientation_term(p, f.points, f.L, {}, 1, nullptr));
  // The mask term reads 2 x 2 footprints: a view one pixel wide is refused, not overrun.
  FitProblem thin;
  thin.views.resize(1);
  FitView& v = thin.views[0];
  v.camera = f.problem.views[0].camera;
  v.width = 1;
  v.height = 9;
  v.weight.assign(9, 0.0f);
  v.angle.assign(9, 0.0f);
  v.mask_distance.assign(9, 1.0f);
  v.silhouette_distance.assign(9, 1.0f);
  try {
    mask_term(thin, f.points, f.L, 0.01, {}, 1, nullptr);
    ADD_FAILURE() << "a 1x9 view was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("2x2"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(orientation_term(thin, f.points, f.L, {}, 1, nullptr));
}

// The grid search is exact: the chamfer value and gradient equal an all-pairs search, with
// strands far from some samples (nothing within reach) and near others.
TEST(FitTerms, ChamferMatchesAnAllPairsSearch) {
  const Fixture& f = fixture();
  const Points points = mixed_points(f);
  const double reach = 0.05, ell = 0.01;
  const Eigen::Index M = f.problem.surface_samples.rows();
  ASSERT_GT(M, 100);
  double total = 0;
  Points expected = Points::Zero(points.rows(), 3);
  int far = 0;
  for (Eigen::Index m = 0; m < M; ++m) {
    const Eigen::RowVector3d q = f.problem.surface_samples.row(m);
    double best = reach * reach;
    Eigen::Index best_i = -1;
    for (Eigen::Index i = 0; i < points.rows(); ++i) {
      const double d = (points.row(i) - q).squaredNorm();
      if (d < best) best = d, best_i = i;
    }
    total += best;
    far += best_i < 0;
    if (best_i >= 0 && best_i % f.L != 0)
      expected.row(best_i) += 2.0 / (ell * ell * M) * (points.row(best_i) - q);
  }
  Points g = Points::Zero(points.rows(), 3);
  EXPECT_NEAR(chamfer_term(f.problem, points, f.L, ell, 1, &g, reach), total / (ell * ell * M),
              1e-12 * total / (ell * ell * M));
  expect_close(g, expected, 1e-12);
  // Strands moved away: most samples have nothing within reach.
  Points away = points;
  away.col(1).array() += 1.0;
  EXPECT_NEAR(chamfer_term(f.problem, away, f.L, ell, 1, nullptr, reach),
              reach * reach / (ell * ell), 1e-9);
  EXPECT_GT(far, 0);
  EXPECT_LT(far, M / 2);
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
