#include "core/scan/icp.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ss::scan {

namespace {

struct Pair {
  Eigen::Vector3d p, q, n;  // source point, target point and target normal, common frame
  double distance;
};

// Keeps the trim_fraction closest of the pairs (ties resolved by order, so deterministic).
void trim(std::vector<Pair>& pairs, float fraction) {
  if (fraction >= 1.0f || pairs.empty()) return;
  const std::size_t keep =
      std::max<std::size_t>(1, std::size_t(std::ceil(fraction * pairs.size())));
  if (keep >= pairs.size()) return;
  std::vector<double> d(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) d[i] = pairs[i].distance;
  std::nth_element(d.begin(), d.begin() + (keep - 1), d.end());
  const double limit = d[keep - 1];
  std::size_t at_limit = 0, below = 0;
  for (const Pair& p : pairs) below += p.distance < limit;
  std::vector<Pair> kept;
  kept.reserve(keep);
  for (const Pair& p : pairs)
    if (p.distance < limit || (p.distance == limit && below + at_limit++ < keep)) kept.push_back(p);
  pairs.swap(kept);
}

std::vector<Pair> gather(const ViewMesh& source, const Eigen::Isometry3d& pose,
                         const MeshPointIndex& target, const CorrespondenceOptions& options,
                         float trim_fraction) {
  const auto found = find_correspondences(source, pose, target, options);
  std::vector<Pair> pairs;
  pairs.reserve(found.size());
  const auto& tp = target.points();
  const auto& tn = target.normals();
  for (const Correspondence& c : found)
    pairs.push_back({pose * source.points[c.source].cast<double>(), tp[c.target].cast<double>(),
                     tn[c.target].cast<double>().normalized(), double(c.distance)});
  trim(pairs, trim_fraction);
  return pairs;
}

double rms_of(const std::vector<Pair>& pairs) {
  if (pairs.empty()) return 0;
  double s = 0;
  for (const Pair& p : pairs) {
    const double r = p.n.dot(p.p - p.q);
    s += r * r;
  }
  return std::sqrt(s / double(pairs.size()));
}

}  // namespace

IcpResult icp_point_to_plane(const ViewMesh& source,
                             const Eigen::Isometry3d& initial_source_to_common,
                             const MeshPointIndex& target, const IcpOptions& options) {
  if (!initial_source_to_common.matrix().allFinite())
    throw std::invalid_argument("icp: the initial pose is not finite");
  if (!(options.trim_fraction > 0 && options.trim_fraction <= 1))
    throw std::invalid_argument("icp: trim_fraction must lie in (0, 1], got " +
                                std::to_string(options.trim_fraction));
  IcpResult result;
  result.source_to_common = initial_source_to_common;
  CorrespondenceOptions search = options.correspondence;
  const float max_radius = search.max_distance;
  for (int it = 0; it < options.max_iterations; ++it) {
    const std::vector<Pair> pairs =
        gather(source, result.source_to_common, target, search, options.trim_fraction);
    if (int(pairs.size()) < options.min_pairs) break;
    // Unknowns x = (omega, t): the update x -> exp([omega]x) p + t, linearised as
    // r + (p x n) . omega + n . t with r the point-to-plane residual.
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const Pair& p : pairs) centre += p.p;
    centre /= double(pairs.size());
    // Rotating about the pairs' centroid keeps the normal equations well scaled.
    for (const Pair& p : pairs) {
      const double r = p.n.dot(p.p - p.q);
      const double w = std::abs(r) <= options.huber_delta ? 1.0 : options.huber_delta / std::abs(r);
      Eigen::Matrix<double, 6, 1> j;
      j.head<3>() = (p.p - centre).cross(p.n);
      j.tail<3>() = p.n;
      A.selfadjointView<Eigen::Lower>().rankUpdate(j, w);
      b -= w * r * j;
    }
    A = A.selfadjointView<Eigen::Lower>();
    // A small Levenberg term keeps directions the surface cannot fix (a plane slides) still.
    A.diagonal().array() += 1e-9 * std::max(1.0, A.trace());
    const Eigen::Matrix<double, 6, 1> x = A.ldlt().solve(b);
    if (!x.allFinite()) break;
    const Eigen::Vector3d omega = x.head<3>();
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    const double angle = omega.norm();
    if (angle > 0) step.linear() = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
    step.translation() = centre - step.linear() * centre + x.tail<3>();
    result.source_to_common = step * result.source_to_common;
    // Re-orthonormalise so that many steps do not drift away from a rotation.
    const Eigen::Quaterniond q(result.source_to_common.linear());
    result.source_to_common.linear() = q.normalized().toRotationMatrix();
    result.iterations = it + 1;
    const double rms = rms_of(pairs);
    search.max_distance =
        std::clamp(float(options.shrink_factor * rms), options.min_distance, max_radius);
    if (angle < options.rotation_tolerance && x.tail<3>().norm() < options.translation_tolerance) {
      result.converged = true;
      break;
    }
  }
  const std::vector<Pair> final_pairs =
      gather(source, result.source_to_common, target, search, options.trim_fraction);
  result.pairs = int(final_pairs.size());
  result.rms = rms_of(final_pairs);
  if (result.pairs < options.min_pairs) result.converged = false;
  return result;
}

}  // namespace ss::scan
