#include "core/fit/strand_pca.hpp"

#include <tbb/parallel_for.h>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ss::fit {

namespace {

Eigen::Map<const Eigen::VectorXd> strand_vector(const StrandParam& param, std::size_t s) {
  const Eigen::Index D = 3 * (param.points - 1);
  return Eigen::Map<const Eigen::VectorXd>(param.offsets.data() + s * D, D);
}

void check_dimension(const StrandPca& pca, const StrandParam& param, const char* who) {
  if (pca.points != param.points || pca.dimension() != 3 * (param.points - 1))
    throw std::invalid_argument(std::string(who) + ": prior fitted for " +
                                std::to_string(pca.points) + " points per strand, strands have " +
                                std::to_string(param.points));
}

}  // namespace

StrandPca fit_strand_pca(const StrandParam& examples, int rank) {
  const std::size_t S = examples.strand_count();
  const int D = 3 * (examples.points - 1);
  if (S < 2) throw std::invalid_argument("fit_strand_pca: need at least two example strands");
  if (rank < 1 || rank > D)
    throw std::invalid_argument("fit_strand_pca: rank " + std::to_string(rank) + " outside [1, " +
                                std::to_string(D) + "]");
  StrandPca pca;
  pca.points = examples.points;
  pca.mean = Eigen::VectorXd::Zero(D);
  for (std::size_t s = 0; s < S; ++s) pca.mean += strand_vector(examples, s);
  pca.mean /= static_cast<double>(S);
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(D, D);
  for (std::size_t s = 0; s < S; ++s) {
    const Eigen::VectorXd x = strand_vector(examples, s) - pca.mean;
    cov.selfadjointView<Eigen::Lower>().rankUpdate(x);
  }
  cov = cov.selfadjointView<Eigen::Lower>();
  cov /= static_cast<double>(S - 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  // Eigen sorts ascending; the prior wants the largest first.
  pca.basis.resize(D, rank);
  pca.sigma.resize(rank);
  for (int k = 0; k < rank; ++k) {
    pca.basis.col(k) = eig.eigenvectors().col(D - 1 - k);
    pca.sigma(k) = std::sqrt(std::max(eig.eigenvalues()(D - 1 - k), 1e-18));
  }
  double rest = 0;
  for (int k = 0; k < D - rank; ++k) rest += std::max(eig.eigenvalues()(k), 0.0);
  pca.residual_sigma = std::sqrt(std::max(rest / D, 1e-18));
  return pca;
}

Eigen::MatrixXd pca_encode(const StrandPca& pca, const StrandParam& param) {
  check_dimension(pca, param, "pca_encode");
  const std::size_t S = param.strand_count();
  Eigen::MatrixXd c(static_cast<Eigen::Index>(S), pca.rank());
  tbb::parallel_for(std::size_t(0), S, [&](std::size_t s) {
    c.row(static_cast<Eigen::Index>(s)) =
        (pca.basis.transpose() * (strand_vector(param, s) - pca.mean)).transpose();
  });
  return c;
}

void pca_decode(const StrandPca& pca, const Eigen::MatrixXd& coefficients, StrandParam* param) {
  check_dimension(pca, *param, "pca_decode");
  const std::size_t S = param->strand_count();
  if (coefficients.rows() != static_cast<Eigen::Index>(S) || coefficients.cols() != pca.rank())
    throw std::invalid_argument("pca_decode: coefficient matrix of the wrong size");
  const Eigen::Index D = pca.dimension();
  tbb::parallel_for(std::size_t(0), S, [&](std::size_t s) {
    Eigen::Map<Eigen::VectorXd> x(param->offsets.data() + s * D, D);
    x = pca.mean + pca.basis * coefficients.row(static_cast<Eigen::Index>(s)).transpose();
  });
}

double strand_pca_prior(const StrandPca& pca, const StrandParam& param, double scale,
                        Points* offset_gradient) {
  check_dimension(pca, param, "strand_pca_prior");
  const std::size_t S = param.strand_count();
  if (S == 0) return 0.0;
  const Eigen::Index D = pca.dimension();
  const double K = pca.rank();
  const double inv_res = 1.0 / (static_cast<double>(D) * pca.residual_sigma * pca.residual_sigma);
  const Eigen::ArrayXd inv_var = pca.sigma.array().square().inverse();
  std::vector<double> value(S);
  tbb::parallel_for(std::size_t(0), S, [&](std::size_t s) {
    const Eigen::VectorXd x = strand_vector(param, s) - pca.mean;
    const Eigen::VectorXd c = pca.basis.transpose() * x;
    const Eigen::VectorXd r = x - pca.basis * c;
    value[s] = (c.array().square() * inv_var).sum() / K + r.squaredNorm() * inv_res;
    if (offset_gradient) {
      // r = (I - B B^T) x is a projection, so d|r|^2/dx = 2 r.
      const Eigen::VectorXd g =
          (2.0 / S) * (pca.basis * (c.array() * inv_var).matrix() / K + r * inv_res);
      Eigen::Map<Eigen::VectorXd>(offset_gradient->data() + s * D, D) += scale * g;
    }
  });
  double total = 0;
  for (double v : value) total += v;
  return total / static_cast<double>(S);
}

}  // namespace ss::fit
