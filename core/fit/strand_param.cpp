#include "core/fit/strand_param.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ss::fit {

std::vector<Eigen::Matrix3d> root_frames(const PointMatrix& roots, const PointMatrix& normals,
                                         const groom::ScalpFrameField& field) {
  if (roots.rows() != normals.rows())
    throw std::invalid_argument("root_frames: " + std::to_string(roots.rows()) + " roots but " +
                                std::to_string(normals.rows()) + " normals");
  std::vector<Eigen::Matrix3d> frames(static_cast<std::size_t>(roots.rows()));
  for (Eigen::Index s = 0; s < roots.rows(); ++s) {
    Eigen::Vector3f n = normals.row(s).transpose();
    if (!(n.norm() > 0) || !n.allFinite()) n = Eigen::Vector3f::UnitY();
    frames[s] = groom::root_frame(field, roots.row(s).transpose(), n.normalized()).cast<double>();
  }
  return frames;
}

StrandParam param_from_strands(const StrandSetData& strands,
                               const std::vector<Eigen::Matrix3d>& frames, int points) {
  if (const std::string problem = strands.validate(); !problem.empty())
    throw std::invalid_argument("param_from_strands: invalid strand set: " + problem);
  if (points < 2) throw std::invalid_argument("param_from_strands: points must be at least 2");
  const std::size_t S = strands.strand_count();
  if (frames.size() != S)
    throw std::invalid_argument("param_from_strands: " + std::to_string(frames.size()) +
                                " frames for " + std::to_string(S) + " strands");
  StrandParam param;
  param.points = points;
  param.frames = frames;
  param.roots.resize(static_cast<Eigen::Index>(S), 3);
  param.offsets.resize(static_cast<Eigen::Index>(S) * (points - 1), 3);
  for (std::size_t s = 0; s < S; ++s) {
    const std::uint32_t begin = strands.offsets[s], n = strands.strand_size(s);
    if (n < 2)
      throw std::invalid_argument("param_from_strands: strand " + std::to_string(s) +
                                  " has fewer than two points");
    std::vector<double> arc(n, 0.0);
    for (std::uint32_t i = 1; i < n; ++i)
      arc[i] =
          arc[i - 1] + (strands.positions.row(begin + i) - strands.positions.row(begin + i - 1))
                           .cast<double>()
                           .norm();
    if (!(arc[n - 1] > 0))
      throw std::invalid_argument("param_from_strands: strand " + std::to_string(s) +
                                  " has zero length");
    std::vector<Eigen::Vector3d> p(static_cast<std::size_t>(points));
    std::uint32_t k = 0;
    for (int l = 0; l < points; ++l) {
      const double t = arc[n - 1] * l / (points - 1);
      while (k + 2 < n && arc[k + 1] < t) ++k;
      const double span = arc[k + 1] - arc[k];
      const double w = span > 0 ? std::clamp((t - arc[k]) / span, 0.0, 1.0) : 0.0;
      p[l] = (1 - w) * strands.positions.row(begin + k).transpose().cast<double>() +
             w * strands.positions.row(begin + k + 1).transpose().cast<double>();
    }
    p[0] = strands.positions.row(begin).transpose().cast<double>();
    p[points - 1] = strands.positions.row(begin + n - 1).transpose().cast<double>();
    param.roots.row(static_cast<Eigen::Index>(s)) = p[0].transpose();
    const Eigen::Matrix3d Ft = frames[s].transpose();
    for (int j = 0; j + 1 < points; ++j)
      param.offsets.row(static_cast<Eigen::Index>(s) * (points - 1) + j) =
          (Ft * (p[j + 1] - p[j])).transpose();
  }
  return param;
}

void param_points(const StrandParam& param, Points* points) {
  const Eigen::Index S = param.roots.rows(), L = param.points;
  points->resize(S * L, 3);
  const double* offsets = param.offsets.data();
  double* out = points->data();
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, S, 64), [&](const auto& range) {
    for (Eigen::Index s = range.begin(); s != range.end(); ++s) {
      const Eigen::Matrix3d& F = param.frames[static_cast<std::size_t>(s)];
      const double f00 = F(0, 0), f01 = F(0, 1), f02 = F(0, 2), f10 = F(1, 0), f11 = F(1, 1),
                   f12 = F(1, 2), f20 = F(2, 0), f21 = F(2, 1), f22 = F(2, 2);
      const double rx = param.roots(s, 0), ry = param.roots(s, 1), rz = param.roots(s, 2);
      double* p = out + 3 * s * L;
      const double* d = offsets + 3 * s * (L - 1);
      p[0] = rx, p[1] = ry, p[2] = rz;
      // The sum of the offsets in the root frame, turned to the world once per point.
      double a = 0, b = 0, c = 0;
      for (Eigen::Index j = 0; j + 1 < L; ++j) {
        a += d[3 * j];
        b += d[3 * j + 1];
        c += d[3 * j + 2];
        double* q = p + 3 * (j + 1);
        q[0] = rx + (f00 * a + f01 * b + f02 * c);
        q[1] = ry + (f10 * a + f11 * b + f12 * c);
        q[2] = rz + (f20 * a + f21 * b + f22 * c);
      }
    }
  });
}

void param_offset_gradient(const StrandParam& param, const Points& point_gradient,
                           Points* offset_gradient) {
  const Eigen::Index S = param.roots.rows(), L = param.points;
  offset_gradient->resize(S * (L - 1), 3);
  const double* in = point_gradient.data();
  double* out = offset_gradient->data();
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, S, 64), [&](const auto& range) {
    for (Eigen::Index s = range.begin(); s != range.end(); ++s) {
      const Eigen::Matrix3d& F = param.frames[static_cast<std::size_t>(s)];
      const double f00 = F(0, 0), f01 = F(0, 1), f02 = F(0, 2), f10 = F(1, 0), f11 = F(1, 1),
                   f12 = F(1, 2), f20 = F(2, 0), f21 = F(2, 1), f22 = F(2, 2);
      const double* g = in + 3 * s * L;
      double* o = out + 3 * s * (L - 1);
      double x = 0, y = 0, z = 0;
      for (Eigen::Index j = L - 2; j >= 0; --j) {
        x += g[3 * (j + 1)];
        y += g[3 * (j + 1) + 1];
        z += g[3 * (j + 1) + 2];
        // F^T times the tail sum.
        o[3 * j] = f00 * x + f10 * y + f20 * z;
        o[3 * j + 1] = f01 * x + f11 * y + f21 * z;
        o[3 * j + 2] = f02 * x + f12 * y + f22 * z;
      }
    }
  });
}

StrandSetData param_to_strands(const StrandParam& param) {
  Points p;
  param_points(param, &p);
  const std::size_t S = param.strand_count();
  StrandSetData out = StrandSetData::uniform(S, static_cast<std::uint32_t>(param.points));
  out.positions = p.cast<float>();
  out.root_normals.resize(static_cast<Eigen::Index>(S), 3);
  for (std::size_t s = 0; s < S; ++s)
    out.root_normals.row(static_cast<Eigen::Index>(s)) = param.frames[s].col(2).cast<float>();
  return out;
}

double mean_segment_length(const StrandParam& param) {
  if (param.offsets.rows() == 0) return 0.0;
  return param.offsets.rowwise().norm().mean();
}

}  // namespace ss::fit
