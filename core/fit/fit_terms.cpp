#include "core/fit/fit_terms.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace ss::fit {

namespace {

void check_points(const Points& points, int L, const char* who) {
  if (L < 2 || points.rows() % L != 0)
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(points.rows()) +
                                " points do not make strands of " + std::to_string(L));
}

// Trilinear interpolation of the grid in double (ScalarGrid::sample is float, too coarse for the
// steps Adam takes late in a fit), points clamped to the box, with the gradient of the
// interpolant (zero along clamped axes).
double sample_grid(const geom::ScalarGrid& g, const Eigen::Vector3d& p, Eigen::Vector3d* grad) {
  const int n[3] = {g.nx, g.ny, g.nz};
  int i0[3];
  double a[3];
  bool inside[3];
  for (int k = 0; k < 3; ++k) {
    const double x = (p[k] - g.origin[k]) / g.spacing;
    const double c = std::clamp(x, 0.0, n[k] - 1.0);
    inside[k] = x > 0 && x < n[k] - 1.0;
    i0[k] = std::min(static_cast<int>(c), n[k] - 2);
    a[k] = c - i0[k];
  }
  double v[2][2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx)
        v[dz][dy][dx] = g.values[g.index(i0[0] + dx, i0[1] + dy, i0[2] + dz)];
  const auto lerp = [](double u, double w, double t) { return u + (w - u) * t; };
  double x00 = lerp(v[0][0][0], v[0][0][1], a[0]), x10 = lerp(v[0][1][0], v[0][1][1], a[0]);
  double x01 = lerp(v[1][0][0], v[1][0][1], a[0]), x11 = lerp(v[1][1][0], v[1][1][1], a[0]);
  const double y0 = lerp(x00, x10, a[1]), y1 = lerp(x01, x11, a[1]);
  if (grad) {
    const double dx0 = lerp(v[0][0][1] - v[0][0][0], v[0][1][1] - v[0][1][0], a[1]);
    const double dx1 = lerp(v[1][0][1] - v[1][0][0], v[1][1][1] - v[1][1][0], a[1]);
    (*grad)[0] = inside[0] ? lerp(dx0, dx1, a[2]) / g.spacing : 0.0;
    (*grad)[1] = inside[1] ? lerp(x10 - x00, x11 - x01, a[2]) / g.spacing : 0.0;
    (*grad)[2] = inside[2] ? (y1 - y0) / g.spacing : 0.0;
  }
  return lerp(y0, y1, a[2]);
}

std::vector<int> view_list(const FitProblem& problem, ViewSubset subset, const char* who) {
  std::vector<int> views;
  if (subset.empty()) {
    for (std::size_t v = 0; v < problem.views.size(); ++v) views.push_back(static_cast<int>(v));
    return views;
  }
  for (int v : subset) {
    if (v < 0 || static_cast<std::size_t>(v) >= problem.views.size())
      throw std::invalid_argument(std::string(who) + ": view index " + std::to_string(v) +
                                  " outside [0, " + std::to_string(problem.views.size()) + ")");
    views.push_back(v);
  }
  return views;
}

double ordered_sum(const std::vector<double>& parts) {
  double total = 0;
  for (double v : parts) total += v;
  return total;
}

}  // namespace

double orientation_term(const FitProblem& problem, const Points& points, int L,
                        const VisibilityOptions& visibility, double scale, Points* gradient,
                        ViewSubset subset, const std::atomic<bool>* cancel) {
  check_points(points, L, "orientation_term");
  const Eigen::Index S = points.rows() / L;
  const std::vector<int> views = view_list(problem, subset, "orientation_term");
  if (S == 0 || views.empty()) return 0.0;
  const double norm =
      static_cast<double>(problem.views.size()) / views.size() / (static_cast<double>(S) * (L - 1));
  std::vector<double> part(static_cast<std::size_t>(S), 0.0);
  // Views outside, strands inside: one view's planes stay in cache while every strand reads
  // them. Each strand's partial sum and gradient rows belong to one task, and views are added
  // in order, so the result does not depend on the thread count.
  for (const int vi : views) {
    if (cancel && cancel->load(std::memory_order_relaxed)) break;
    const FitView& view = problem.views[static_cast<std::size_t>(vi)];
    const double fx = view.camera.fx, fy = view.camera.fy, cx = view.camera.cx, cy = view.camera.cy;
    tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, S, 16), [&](const auto& range) {
      std::vector<Eigen::Vector3d> cam(static_cast<std::size_t>(L));
      std::vector<Eigen::Vector2d> uv(static_cast<std::size_t>(L));
      for (Eigen::Index s = range.begin(); s != range.end(); ++s) {
        for (int l = 0; l < L; ++l) {
          cam[l] = view.rotation * points.row(s * L + l).transpose() + view.translation;
          uv[l] = {fx * cam[l].x() / cam[l].z() + cx, fy * cam[l].y() / cam[l].z() + cy};
        }
        double sum = 0;
        for (int j = 0; j + 1 < L; ++j) {
          const Eigen::Vector3d &c0 = cam[j], &c1 = cam[j + 1];
          if (!(c0.z() > 1e-6) || !(c1.z() > 1e-6)) continue;
          const Eigen::Vector2d mid = 0.5 * (uv[j] + uv[j + 1]);
          if (!(mid.x() >= 0 && mid.y() >= 0 && mid.x() < view.width && mid.y() < view.height))
            continue;
          // The small depth buffer first: most points are hidden in most views.
          const double zmid = 0.5 * (c0.z() + c1.z());
          if (zmid > view.depth_at(mid.x(), mid.y()) + visibility.tolerance) continue;
          const std::size_t pix =
              static_cast<std::size_t>(mid.y()) * view.width + static_cast<std::size_t>(mid.x());
          const float w = view.weight[pix];
          if (!(w > 0)) continue;
          const Eigen::Vector2d d = uv[j + 1] - uv[j];
          const double r2 = d.squaredNorm();
          if (!(r2 > 1e-12)) continue;
          const double theta = std::atan2(d.x(), d.y());
          double delta = theta - view.angle[pix];
          delta -= std::numbers::pi * std::round(delta / std::numbers::pi);
          sum += w * std::abs(delta);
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
        part[static_cast<std::size_t>(s)] += sum;
      }
    });
  }
  return norm * ordered_sum(part);
}

double mask_term(const FitProblem& problem, const Points& points, int L, double length_scale,
                 const VisibilityOptions& visibility, double scale, Points* gradient,
                 ViewSubset subset, const std::atomic<bool>* cancel) {
  check_points(points, L, "mask_term");
  const Eigen::Index S = points.rows() / L;
  const std::vector<int> views = view_list(problem, subset, "mask_term");
  if (S == 0 || views.empty()) return 0.0;
  const double norm = 1.0 / (static_cast<double>(points.rows()) * views.size());
  std::vector<double> part(static_cast<std::size_t>(S), 0.0);
  // Loop order and determinism as in orientation_term.
  for (const int vi : views) {
    if (cancel && cancel->load(std::memory_order_relaxed)) break;
    const FitView& view = problem.views[static_cast<std::size_t>(vi)];
    const double fx = view.camera.fx, fy = view.camera.fy;
    const double k = view.mask_depth / (fx * length_scale);
    tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, S, 16), [&](const auto& range) {
      for (Eigen::Index s = range.begin(); s != range.end(); ++s) {
        double sum = 0;
        for (int l = 0; l < L; ++l) {
          const Eigen::Index row = s * L + l;
          const Eigen::Vector3d c = view.rotation * points.row(row).transpose() + view.translation;
          if (!(c.z() > 1e-6)) continue;
          const double u = fx * c.x() / c.z() + view.camera.cx,
                       v = fy * c.y() / c.z() + view.camera.cy;
          if (!(u >= 0 && v >= 0 && u < view.width && v < view.height)) continue;
          const std::vector<float>& field = c.z() <= view.depth_at(u, v) + visibility.tolerance
                                                ? view.mask_distance
                                                : view.silhouette_distance;
          // Bilinear on pixel centres, clamped at the border.
          const double x = std::clamp(u - 0.5, 0.0, view.width - 1.0);
          const double y = std::clamp(v - 0.5, 0.0, view.height - 1.0);
          const int x0 = std::min(static_cast<int>(x), std::max(view.width - 2, 0));
          const int y0 = std::min(static_cast<int>(y), std::max(view.height - 2, 0));
          const int x1 = std::min(x0 + 1, view.width - 1), y1 = std::min(y0 + 1, view.height - 1);
          const double ax = x - x0, ay = y - y0;
          const float* r0 = field.data() + static_cast<std::size_t>(y0) * view.width;
          const float* r1 = field.data() + static_cast<std::size_t>(y1) * view.width;
          const double d00 = r0[x0], d10 = r0[x1], d01 = r1[x0], d11 = r1[x1];
          if (d00 == 0 && d10 == 0 && d01 == 0 && d11 == 0) continue;
          const double D =
              (1 - ay) * ((1 - ax) * d00 + ax * d10) + ay * ((1 - ax) * d01 + ax * d11);
          sum += k * k * D * D;
          if (!gradient) continue;
          // Clamped coordinates have no derivative along the clamped axis.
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
        part[static_cast<std::size_t>(s)] += sum;
      }
    });
  }
  return norm * ordered_sum(part);
}

double chamfer_term(const FitProblem& problem, const Points& points, int L, double length_scale,
                    double scale, Points* gradient, double reach) {
  check_points(points, L, "chamfer_term");
  const Eigen::Index M = problem.surface_samples.rows(), P = points.rows();
  if (M == 0 || P == 0) return 0.0;
  // Uniform grid over the points, about four points per occupied cell on hair-like sets.
  const Eigen::RowVector3d lo = points.colwise().minCoeff(), hi = points.colwise().maxCoeff();
  const Eigen::RowVector3d extent = (hi - lo).cwiseMax(1e-9);
  const double volume = extent.prod();
  double cell = std::cbrt(volume / std::max<double>(1.0, P / 4.0));
  cell = std::max({cell, extent.maxCoeff() / 256.0, reach / 8, 1e-6});
  Eigen::Vector3i n;
  for (int a = 0; a < 3; ++a) n[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / cell)));
  const auto cell_of = [&](const Eigen::RowVector3d& p, int a) {
    return std::clamp(static_cast<int>(std::floor((p[a] - lo[a]) / cell)), 0, n[a] - 1);
  };
  const std::size_t cells = static_cast<std::size_t>(n.x()) * n.y() * n.z();
  std::vector<std::uint32_t> start(cells + 1, 0), order(static_cast<std::size_t>(P));
  std::vector<std::uint32_t> id(static_cast<std::size_t>(P));
  for (Eigen::Index i = 0; i < P; ++i) {
    const Eigen::RowVector3d p = points.row(i);
    id[i] =
        static_cast<std::uint32_t>(cell_of(p, 0) + n.x() * (cell_of(p, 1) + n.y() * cell_of(p, 2)));
    ++start[id[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (Eigen::Index i = 0; i < P; ++i) order[fill[id[i]]++] = static_cast<std::uint32_t>(i);
  }
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> nearest(static_cast<std::size_t>(M));
  std::vector<double> dist2(static_cast<std::size_t>(M));
  tbb::parallel_for(Eigen::Index(0), M, [&](Eigen::Index m) {
    const Eigen::RowVector3d q = problem.surface_samples.row(m);
    const int ci = cell_of(q, 0), cj = cell_of(q, 1), ck = cell_of(q, 2);
    const double reach2 = reach * reach;
    double best = reach2;
    std::uint32_t best_i = kNone;
    // Rings beyond reach + one cell cannot hold a point within reach.
    const int max_ring = std::min(n.maxCoeff(), static_cast<int>(std::ceil(reach / cell)) + 1);
    for (int r = 0; r <= max_ring; ++r) {
      for (int k = ck - r; k <= ck + r; ++k) {
        if (k < 0 || k >= n.z()) continue;
        for (int j = cj - r; j <= cj + r; ++j) {
          if (j < 0 || j >= n.y()) continue;
          const bool face = std::abs(k - ck) == r || std::abs(j - cj) == r;
          for (int i = ci - r; i <= ci + r; i += (face || r == 0) ? 1 : 2 * r) {
            if (i < 0 || i >= n.x()) continue;
            const std::size_t c = static_cast<std::size_t>(i) + n.x() * (j + n.y() * k);
            for (std::uint32_t e = start[c]; e < start[c + 1]; ++e) {
              const std::uint32_t pi = order[e];
              const double d = (points.row(pi) - q).squaredNorm();
              if (d < best || (d == best && best_i != kNone && pi < best_i)) best = d, best_i = pi;
            }
          }
        }
      }
      // Cells of the next ring lie at least r cells from the (clamped) query's cell.
      if (best_i != kNone && best <= (r * cell) * (r * cell)) break;
    }
    nearest[m] = best_i;
    dist2[m] = best;
  });
  const double inv = 1.0 / (length_scale * length_scale * M);
  if (gradient)
    for (Eigen::Index m = 0; m < M; ++m) {
      if (nearest[m] == kNone || nearest[m] % L == 0) continue;  // nothing near, or a root
      gradient->row(nearest[m]) +=
          (scale * 2 * inv) * (points.row(nearest[m]) - problem.surface_samples.row(m));
    }
  return inv * ordered_sum(dist2);
}

double volume_term(const FitProblem& problem, const Points& points, int L, double length_scale,
                   double scale, Points* gradient) {
  check_points(points, L, "volume_term");
  const Eigen::Index S = points.rows() / L;
  if (S == 0 || problem.volume.empty()) return 0.0;
  const double norm = 1.0 / (static_cast<double>(S) * (L - 1) * length_scale * length_scale);
  std::vector<double> part(static_cast<std::size_t>(S), 0.0);
  tbb::parallel_for(Eigen::Index(0), S, [&](Eigen::Index s) {
    double sum = 0;
    for (int l = 1; l < L; ++l) {
      const Eigen::Index row = s * L + l;
      const Eigen::Vector3d p = points.row(row).transpose();
      const Eigen::Vector3d box_lo = problem.volume.origin.cast<double>();
      const Eigen::Vector3d box_hi = problem.volume.box_max().cast<double>();
      const Eigen::Vector3d pc = p.cwiseMax(box_lo).cwiseMin(box_hi);
      Eigen::Vector3d grad;
      double phi = sample_grid(problem.volume, pc, &grad);
      // Beyond the grid the distance keeps growing with the distance to the box.
      const Eigen::Vector3d out = p - pc;
      const double o = out.norm();
      if (o > 0) {
        phi += o;
        grad += out / o;
      }
      if (!(phi > 0)) continue;
      sum += phi * phi;
      if (gradient) gradient->row(row) += (scale * norm * 2 * phi) * grad.transpose();
    }
    part[static_cast<std::size_t>(s)] = sum;
  });
  return norm * ordered_sum(part);
}

double length_term(const StrandParam& param, const std::vector<double>& rest_length, double scale,
                   Points* offset_gradient) {
  const std::size_t S = param.strand_count();
  const int G = param.segments();
  if (rest_length.size() != S)
    throw std::invalid_argument("length_term: one rest length per strand needed");
  if (S == 0 || G < 1) return 0.0;
  const double norm = 1.0 / (static_cast<double>(S) * G);
  std::vector<double> part(S, 0.0);
  tbb::parallel_for(std::size_t(0), S, [&](std::size_t s) {
    const double l = rest_length[s];
    double sum = 0;
    for (int j = 0; j < G; ++j) {
      const Eigen::Index row = static_cast<Eigen::Index>(s) * G + j;
      const Eigen::RowVector3d d = param.offsets.row(row);
      const double len = d.norm();
      const double e = (len - l) / l;
      sum += e * e;
      if (offset_gradient && len > 0)
        offset_gradient->row(row) += (scale * norm * 2 * e / (l * len)) * d;
    }
    part[s] = sum;
  });
  return norm * ordered_sum(part);
}

double curvature_term(const StrandParam& param, const std::vector<double>& rest_length,
                      double scale, Points* offset_gradient) {
  const std::size_t S = param.strand_count();
  const int G = param.segments();
  if (rest_length.size() != S)
    throw std::invalid_argument("curvature_term: one rest length per strand needed");
  if (S == 0 || G < 2) return 0.0;
  const double norm = 1.0 / (static_cast<double>(S) * (G - 1));
  std::vector<double> part(S, 0.0);
  tbb::parallel_for(std::size_t(0), S, [&](std::size_t s) {
    const double il2 = 1.0 / (rest_length[s] * rest_length[s]);
    double sum = 0;
    for (int j = 0; j + 1 < G; ++j) {
      const Eigen::Index row = static_cast<Eigen::Index>(s) * G + j;
      const Eigen::RowVector3d dd = param.offsets.row(row + 1) - param.offsets.row(row);
      sum += dd.squaredNorm() * il2;
      if (offset_gradient) {
        const Eigen::RowVector3d g = (scale * norm * 2 * il2) * dd;
        offset_gradient->row(row + 1) += g;
        offset_gradient->row(row) -= g;
      }
    }
    part[s] = sum;
  });
  return norm * ordered_sum(part);
}

}  // namespace ss::fit
