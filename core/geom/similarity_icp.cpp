#include "core/geom/similarity_icp.hpp"

#include "core/geom/point_kd_tree.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace ss::geom {

namespace {

struct Pair {
  float distance2;
  std::uint32_t source, target;
};

void check_points(const std::vector<Eigen::Vector3f>& points, const char* what) {
  if (points.empty()) throw std::invalid_argument(std::string("similarity_icp: no ") + what);
  for (const Eigen::Vector3f& p : points)
    if (!p.allFinite())
      throw std::invalid_argument(std::string("similarity_icp: non-finite ") + what + " point");
}

// Nearest target of every moved source point, the closest trim_fraction of them kept.
std::vector<Pair> trimmed_pairs(const std::vector<Eigen::Vector3f>& source,
                                const Eigen::Affine3f& pose, const PointKdTree& tree,
                                const SimilarityIcpOptions& options) {
  std::vector<Pair> pairs(source.size());
  tbb::parallel_for(std::size_t(0), source.size(), [&](std::size_t i) {
    const Eigen::Vector3f q = pose * source[i];
    std::uint32_t index = 0;
    float d2 = 0;
    nanoflann::KNNResultSet<float, std::uint32_t> result(1);
    result.init(&index, &d2);
    tree.findNeighbors(result, q.data(), nanoflann::SearchParams());
    pairs[i] = {d2, static_cast<std::uint32_t>(i), index};
  });
  const float max2 = options.max_distance * options.max_distance;
  pairs.erase(std::remove_if(pairs.begin(), pairs.end(),
                             [&](const Pair& p) { return !(p.distance2 <= max2); }),
              pairs.end());
  const std::size_t keep = static_cast<std::size_t>(
      std::ceil(static_cast<double>(pairs.size()) * options.trim_fraction));
  // Ties broken by index, so the kept set never depends on the sort's implementation.
  const auto closer = [](const Pair& a, const Pair& b) {
    return a.distance2 != b.distance2 ? a.distance2 < b.distance2 : a.source < b.source;
  };
  if (keep < pairs.size()) {
    std::nth_element(pairs.begin(), pairs.begin() + static_cast<std::ptrdiff_t>(keep), pairs.end(),
                     closer);
    pairs.resize(keep);
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const Pair& a, const Pair& b) { return a.source < b.source; });
  return pairs;
}

double pair_rms(const std::vector<Pair>& pairs) {
  double sum = 0;
  for (const Pair& p : pairs) sum += p.distance2;
  return pairs.empty() ? 0 : std::sqrt(sum / static_cast<double>(pairs.size()));
}

}  // namespace

SimilarityIcpResult similarity_icp(const std::vector<Eigen::Vector3f>& source,
                                   const std::vector<Eigen::Vector3f>& target,
                                   const Eigen::Affine3d& initial,
                                   const SimilarityIcpOptions& options) {
  check_points(source, "source");
  check_points(target, "target");
  if (options.max_iterations < 1 || !(options.trim_fraction > 0 && options.trim_fraction <= 1) ||
      !(options.max_distance > 0) || options.min_pairs < 3 || !initial.matrix().allFinite())
    throw std::invalid_argument("similarity_icp: bad options");
  PointVectorAdaptor adaptor{&target};
  PointKdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();

  SimilarityIcpResult result;
  result.transform = initial;
  double previous = std::numeric_limits<double>::infinity();
  for (int it = 0; it < options.max_iterations; ++it) {
    const std::vector<Pair> pairs =
        trimmed_pairs(source, result.transform.cast<float>(), tree, options);
    result.pairs = static_cast<int>(pairs.size());
    result.rms = pair_rms(pairs);
    if (result.pairs < options.min_pairs) return result;
    if (std::abs(previous - result.rms) < options.tolerance) {
      result.converged = true;
      break;
    }
    previous = result.rms;
    Eigen::Matrix3Xd from(3, pairs.size()), to(3, pairs.size());
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      from.col(static_cast<Eigen::Index>(i)) = source[pairs[i].source].cast<double>();
      to.col(static_cast<Eigen::Index>(i)) = target[pairs[i].target].cast<double>();
    }
    result.transform.matrix() = Eigen::umeyama(from, to, options.scale);
    result.iterations = it + 1;
  }
  if (!result.converged) {  // the rms of the last pose solved for
    const std::vector<Pair> pairs =
        trimmed_pairs(source, result.transform.cast<float>(), tree, options);
    result.pairs = static_cast<int>(pairs.size());
    result.rms = pair_rms(pairs);
  }
  result.scale = std::cbrt(result.transform.linear().determinant());
  return result;
}

}  // namespace ss::geom
