#include "render/gaussian_splats.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ss {

std::size_t StrandGaussians::count_for(float fraction) const {
  if (strand_prefix.size() <= 1) return 0;
  const std::size_t k_strands = strand_prefix.size() - 1;
  if (!(fraction > 0.f)) fraction = 0.f;
  const auto k = static_cast<std::size_t>(std::ceil(std::min(fraction, 1.f) * k_strands));
  return strand_prefix[std::clamp<std::size_t>(k, 1, k_strands)];
}

Eigen::Vector3f StrandGaussians::half_axis(std::size_t g) const {
  const auto q = rotations.row(static_cast<Eigen::Index>(g));
  const Eigen::Quaternionf r(q(0), q(1), q(2), q(3));
  return r * Eigen::Vector3f(scales(static_cast<Eigen::Index>(g), 0), 0.f, 0.f);
}

Eigen::Matrix3f StrandGaussians::covariance(std::size_t g) const {
  const auto q = rotations.row(static_cast<Eigen::Index>(g));
  return gaussian_covariance(Eigen::Quaternionf(q(0), q(1), q(2), q(3)),
                             scales.row(static_cast<Eigen::Index>(g)).transpose());
}

StrandGaussians strand_gaussians(const StrandSetData& strands, float radius_m,
                                 const Eigen::Vector3f& default_colour,
                                 const std::vector<std::uint32_t>& order) {
  if (!std::isfinite(radius_m) || radius_m <= 0.f)
    throw std::invalid_argument("strand Gaussians: the hair radius must be positive and finite (" +
                                std::to_string(radius_m) + " m)");
  const std::size_t n_points = strands.point_count();
  const std::size_t n_strands = strands.strand_count();
  if (strands.offsets.empty() ? n_points != 0
                              : strands.offsets.front() != 0 || strands.offsets.back() != n_points)
    throw std::invalid_argument("strand Gaussians: the offsets do not span the " +
                                std::to_string(n_points) + " points");
  for (std::size_t s = 0; s < n_strands; ++s)
    if (strands.offsets[s + 1] < strands.offsets[s])
      throw std::invalid_argument("strand Gaussians: offsets decrease at strand " +
                                  std::to_string(s));
  const bool has_colours = strands.colors.rows() > 0;
  if (has_colours && strands.colors.rows() != static_cast<Eigen::Index>(n_points))
    throw std::invalid_argument("strand Gaussians: " + std::to_string(strands.colors.rows()) +
                                " colours for " + std::to_string(n_points) + " points");
  std::vector<std::uint32_t> taken = order;
  if (taken.empty()) {
    taken.resize(n_strands);
    for (std::size_t s = 0; s < n_strands; ++s) taken[s] = static_cast<std::uint32_t>(s);
  }
  for (const std::uint32_t s : taken)
    if (s >= n_strands)
      throw std::invalid_argument("strand Gaussians: the order names strand " + std::to_string(s) +
                                  " of " + std::to_string(n_strands));

  // Count first so the arrays are sized once (the demo has a million segments).
  auto usable = [&](std::uint32_t i) {
    const Eigen::Vector3f a = strands.positions.row(i).transpose();
    const Eigen::Vector3f b = strands.positions.row(i + 1).transpose();
    return a.allFinite() && b.allFinite() && (b - a).squaredNorm() > 0.f;
  };
  std::size_t total = 0;
  for (const std::uint32_t s : taken)
    for (std::uint32_t i = strands.offsets[s]; i + 1 < strands.offsets[s + 1]; ++i)
      total += usable(i) ? 1 : 0;

  StrandGaussians g;
  const auto rows = static_cast<Eigen::Index>(total);
  g.centres.resize(rows, 3);
  g.scales.resize(rows, 3);
  g.rotations.resize(rows, 4);
  g.opacities = Eigen::VectorXf::Ones(rows);
  g.colours.resize(rows, 3);
  g.params.resize(rows);
  g.strands.reserve(total);
  g.strand_prefix.reserve(taken.size() + 1);
  g.strand_prefix.push_back(0);
  g.has_colours = has_colours;
  Eigen::Index k = 0;
  for (const std::uint32_t s : taken) {
    const std::uint32_t begin = strands.offsets[s], end = strands.offsets[s + 1];
    const float last = end - begin > 1 ? static_cast<float>(end - begin - 1) : 1.f;
    for (std::uint32_t i = begin; i + 1 < end; ++i) {
      if (!usable(i)) continue;
      const Eigen::Vector3f a = strands.positions.row(i).transpose();
      const Eigen::Vector3f b = strands.positions.row(i + 1).transpose();
      const Eigen::Vector3f d = b - a;
      g.centres.row(k) = 0.5f * (a + b).transpose();
      g.scales.row(k) << 0.5f * d.norm(), radius_m, radius_m;
      const Eigen::Quaternionf q = x_axis_rotation(d);
      g.rotations.row(k) << q.w(), q.x(), q.y(), q.z();
      g.colours.row(k) =
          has_colours
              ? Eigen::RowVector3f(0.5f * (strands.colors.row(i) + strands.colors.row(i + 1)))
              : default_colour.transpose();
      g.params(k) = (static_cast<float>(i - begin) + 0.5f) / last;
      g.strands.push_back(s);
      ++k;
    }
    // Strands of one point (or only degenerate segments) take no Gaussians but keep their place
    // in the order, so a level-of-detail fraction means the same strands in every style.
    g.strand_prefix.push_back(static_cast<std::uint32_t>(k));
  }
  return g;
}

Eigen::Quaternionf x_axis_rotation(const Eigen::Vector3f& direction) {
  const float n = direction.norm();
  if (!(n > 0.f) || !std::isfinite(n)) return Eigen::Quaternionf::Identity();
  // setFromTwoVectors picks a stable axis for the antiparallel case.
  return Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitX(), direction / n);
}

Eigen::Matrix3f gaussian_covariance(const Eigen::Quaternionf& rotation,
                                    const Eigen::Vector3f& scales) {
  const Eigen::Matrix3f rs = rotation.normalized().toRotationMatrix() * scales.asDiagonal();
  return rs * rs.transpose();
}

Eigen::Matrix3f segment_covariance(const Eigen::Vector3f& p0, const Eigen::Vector3f& p1,
                                   float radius_m) {
  const Eigen::Vector3f d = p1 - p0;
  return gaussian_covariance(x_axis_rotation(d),
                             Eigen::Vector3f(0.5f * d.norm(), radius_m, radius_m));
}

Eigen::Matrix<float, 2, 3> pixel_jacobian(const ViewCamera& camera, const Eigen::Vector3f& world) {
  const Eigen::Matrix4f m = camera.projection * camera.view;
  const Eigen::Vector4f c = m * world.homogeneous();
  Eigen::Matrix<float, 2, 3> j = Eigen::Matrix<float, 2, 3>::Zero();
  if (!(c.w() > 0.f)) return j;
  // u = (x/w + 1) W/2 and v = (1 - y/w) H/2, differentiated by the quotient rule.
  const Eigen::RowVector3f mx = m.row(0).head<3>(), my = m.row(1).head<3>(),
                           mw = m.row(3).head<3>();
  const float inv_w = 1.f / c.w();
  j.row(0) = 0.5f * static_cast<float>(camera.width) * inv_w * (mx - c.x() * inv_w * mw);
  j.row(1) = -0.5f * static_cast<float>(camera.height) * inv_w * (my - c.y() * inv_w * mw);
  return j;
}

Eigen::Matrix2f project_covariance(const ViewCamera& camera, const Eigen::Vector3f& centre,
                                   const Eigen::Matrix3f& covariance) {
  const Eigen::Matrix<float, 2, 3> j = pixel_jacobian(camera, centre);
  return j * covariance * j.transpose();
}

MipFiltered mip_filter(const Eigen::Matrix2f& covariance_2d, float s_px2) {
  MipFiltered out{covariance_2d, 1.f};
  if (!(s_px2 > 0.f)) return out;
  out.covariance += s_px2 * Eigen::Matrix2f::Identity();
  const float det = std::max(covariance_2d.determinant(), 0.f);
  const float det_filtered = out.covariance.determinant();
  out.opacity_scale = det_filtered > 0.f ? std::sqrt(det / det_filtered) : 0.f;
  return out;
}

Eigen::Matrix2f splat_semi_axes(const Eigen::Matrix2f& c) {
  // Closed form for a symmetric 2 x 2, the same as the vertex shader uses.
  const float a = c(0, 0), b = 0.5f * (c(0, 1) + c(1, 0)), d = c(1, 1);
  const float mid = 0.5f * (a + d);
  const float rad = std::sqrt(0.25f * (a - d) * (a - d) + b * b);
  const float l1 = std::max(mid + rad, 0.f), l2 = std::max(mid - rad, 0.f);
  Eigen::Vector2f e1 = std::abs(b) > 1e-12f * std::max(1.f, std::abs(mid))
                           ? Eigen::Vector2f(l1 - d, b).normalized()
                           : (a >= d ? Eigen::Vector2f(1.f, 0.f) : Eigen::Vector2f(0.f, 1.f));
  const Eigen::Vector2f e2(-e1.y(), e1.x());
  Eigen::Matrix2f axes;
  axes.col(0) = std::sqrt(l1) * e1;
  axes.col(1) = std::sqrt(l2) * e2;
  return axes;
}

float splat_alpha(const Eigen::Matrix2f& covariance_2d, float opacity,
                  const Eigen::Vector2f& offset_px) {
  const float det = covariance_2d.determinant();
  if (!(det > 0.f) || !std::isfinite(det)) return 0.f;
  const float power = -0.5f * offset_px.dot(covariance_2d.inverse() * offset_px);
  return opacity * std::exp(power);
}

std::vector<float> view_depths(const PointMatrix& centres, std::size_t count,
                               const Eigen::Matrix4f& model_view) {
  count = std::min(count, static_cast<std::size_t>(centres.rows()));
  std::vector<float> depths(count);
  const Eigen::RowVector4f z = -model_view.row(2);
  for (std::size_t i = 0; i < count; ++i)
    depths[i] = z.head<3>().dot(centres.row(static_cast<Eigen::Index>(i))) + z(3);
  return depths;
}

std::vector<std::uint32_t> back_to_front_order(const std::vector<float>& depths) {
  const std::size_t n = depths.size();
  // Keys whose unsigned order is decreasing depth: the usual float-to-ordered-integer map, then
  // complemented. NaN becomes +infinity so it sorts first (farthest).
  std::vector<std::uint32_t> keys(n), order(n), keys_tmp(n), order_tmp(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float d = std::isnan(depths[i]) ? std::numeric_limits<float>::infinity() : depths[i];
    const std::uint32_t bits = std::bit_cast<std::uint32_t>(d == 0.f ? 0.f : d);
    const std::uint32_t ascending = (bits & 0x80000000u) ? ~bits : (bits | 0x80000000u);
    keys[i] = ~ascending;
    order[i] = static_cast<std::uint32_t>(i);
  }
  // Three stable counting passes of 11, 11 and 10 bits; a pass whose digit is the same for every
  // key is skipped.
  constexpr int kShifts[3] = {0, 11, 22};
  for (const int shift : kShifts) {
    std::array<std::uint32_t, 2048> count{};
    for (std::size_t i = 0; i < n; ++i) ++count[(keys[i] >> shift) & 2047u];
    if (n == 0 || count[(keys[0] >> shift) & 2047u] == n) continue;
    std::uint32_t sum = 0;
    for (auto& c : count) {
      const std::uint32_t c0 = c;
      c = sum;
      sum += c0;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t slot = count[(keys[i] >> shift) & 2047u]++;
      keys_tmp[slot] = keys[i];
      order_tmp[slot] = order[i];
    }
    keys.swap(keys_tmp);
    order.swap(order_tmp);
  }
  return order;
}

}  // namespace ss
