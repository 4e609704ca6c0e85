#pragma once
// Rigid + uniform scale registration of a point set onto another: trimmed point-to-point ICP
// whose every step is the closed-form least-squares similarity of the kept pairs (Umeyama 1991).
// Metres.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <limits>
#include <vector>

namespace ss::geom {

struct SimilarityIcpOptions {
  int max_iterations = 40;
  // Only the closest trim_fraction of the pairs enter a step: the parts of either set that the
  // other does not have (a bust cut lower, a hull that fills a concavity) are left out.
  float trim_fraction = 0.8f;
  float max_distance = std::numeric_limits<float>::infinity();  // pairs farther apart are dropped
  bool scale = true;                                            // false: rigid only
  double tolerance = 1e-6;  // metres of change of the trimmed rms below which ICP has converged
  int min_pairs = 10;
};

struct SimilarityIcpResult {
  // source -> target: x' = scale * R x + t, as one matrix (scale times rotation in the upper left).
  Eigen::Affine3d transform = Eigen::Affine3d::Identity();
  double scale = 1;
  double rms = 0;  // metres, over the kept pairs at the final pose
  int pairs = 0;   // kept pairs at the final pose
  int iterations = 0;
  bool converged = false;
};

// Moves `source` (starting at `initial`) onto `target`: each iteration pairs every moved source
// point with its nearest target point (k-d tree), keeps the closest trim_fraction of the pairs
// within max_distance and solves for the similarity (or rigid motion) that best maps the kept
// source points onto their partners. Stops when the trimmed rms changes by less than tolerance,
// after max_iterations, or with fewer than min_pairs pairs (converged = false). Deterministic.
// Throws std::invalid_argument for empty sets, non-finite points or bad options.
SimilarityIcpResult similarity_icp(const std::vector<Eigen::Vector3f>& source,
                                   const std::vector<Eigen::Vector3f>& target,
                                   const Eigen::Affine3d& initial,
                                   const SimilarityIcpOptions& options = {});

}  // namespace ss::geom
