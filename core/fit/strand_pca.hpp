#pragma once
// A linear strand prior: principal components of strand shapes expressed in each strand's root
// frame (the alignment of seed 000 §1.1/§1.2, every strand starting at 0 in its TBN basis), as
// flattened per-segment offsets. Usable as a regulariser (strand_pca_prior) or as the
// parametrisation itself (offsets = mean + basis * coefficients).
#include "core/fit/strand_param.hpp"

#include <Eigen/Core>

namespace ss::fit {

struct StrandPca {
  int points = 0;             // L of the strands it was fitted on
  Eigen::VectorXd mean;       // 3 (L - 1): mean local offsets (x, y, z of segment 0, then 1, ...)
  Eigen::MatrixXd basis;      // 3 (L - 1) x K, orthonormal columns, by decreasing variance
  Eigen::VectorXd sigma;      // K standard deviations along the columns, metres
  double residual_sigma = 0;  // RMS per coordinate of what the K components leave, metres
  int rank() const { return static_cast<int>(basis.cols()); }
  int dimension() const { return static_cast<int>(mean.size()); }
};

// Fits the K = `rank` leading components of the strands of `examples` (their offsets in their
// root frames). Tiny variances are floored at 1e-9 m so the prior stays finite. Throws
// std::invalid_argument for rank outside [1, 3 (L - 1)] or fewer than two example strands.
StrandPca fit_strand_pca(const StrandParam& examples, int rank);

// Coefficients (S x K) of the strands of `param` (projection onto the basis).
Eigen::MatrixXd pca_encode(const StrandPca& pca, const StrandParam& param);

// Replaces param->offsets by mean + basis * coefficients (one row per strand).
void pca_decode(const StrandPca& pca, const Eigen::MatrixXd& coefficients, StrandParam* param);

// The prior of the strands' offsets, averaged over strands: sum_k c_k^2 / sigma_k^2 / K plus the
// squared residual off the subspace divided by (dimension * residual_sigma^2). Adds its gradient
// wrt the offsets, times `scale`, to *offset_gradient when not null. Throws
// std::invalid_argument when the prior was fitted for another L.
double strand_pca_prior(const StrandPca& pca, const StrandParam& param, double scale,
                        Points* offset_gradient);

}  // namespace ss::fit
