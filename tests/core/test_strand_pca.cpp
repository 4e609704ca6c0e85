// The PCA strand prior: fitted shapes, encode/decode, prior value and gradient.
#include "core/fit/strand_pca.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ss::fit {
namespace {

// Strands whose local offsets are a mean plus two random multiples of fixed shapes.
StrandParam two_mode_strands(int S, int L, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  StrandParam p;
  p.points = L;
  p.roots = Points::Zero(S, 3);
  p.frames.assign(S, Eigen::Matrix3d::Identity());
  p.offsets.resize(static_cast<Eigen::Index>(S) * (L - 1), 3);
  for (int s = 0; s < S; ++s) {
    const double a = normal(rng) * 0.002, b = normal(rng) * 0.0005;
    for (int j = 0; j < L - 1; ++j) {
      const double t = static_cast<double>(j) / (L - 2);
      p.offsets.row(s * (L - 1) + j) << a * std::sin(3 * t) + noise * normal(rng),
          -0.003 + b * t + noise * normal(rng), a * 0.5 + noise * normal(rng);
    }
  }
  return p;
}

TEST(StrandPca, FindsTheModesOfTheExamples) {
  const StrandParam examples = two_mode_strands(500, 20, 1e-6, 1);
  const StrandPca pca = fit_strand_pca(examples, 2);
  EXPECT_EQ(pca.rank(), 2);
  EXPECT_EQ(pca.dimension(), 57);
  EXPECT_GT(pca.sigma(0), pca.sigma(1));
  EXPECT_LT(pca.residual_sigma, 1e-5);
  // Orthonormal basis.
  EXPECT_LT((pca.basis.transpose() * pca.basis - Eigen::Matrix2d::Identity()).norm(), 1e-9);
  // New strands of the same family are reproduced by their two coefficients.
  StrandParam fresh = two_mode_strands(10, 20, 1e-6, 2);
  const Points original = fresh.offsets;
  pca_decode(pca, pca_encode(pca, fresh), &fresh);
  EXPECT_LT((fresh.offsets - original).cwiseAbs().maxCoeff(), 2e-5);
}

TEST(StrandPca, PriorIsLowerForTypicalStrandsAndItsGradientIsExact) {
  const StrandParam examples = two_mode_strands(400, 12, 1e-5, 4);
  const StrandPca pca = fit_strand_pca(examples, 3);
  StrandParam typical = two_mode_strands(5, 12, 1e-5, 5);
  StrandParam odd = typical;
  for (Eigen::Index i = 0; i < odd.offsets.rows(); ++i) odd.offsets(i, 2) += 0.002;
  EXPECT_LT(strand_pca_prior(pca, typical, 1, nullptr), strand_pca_prior(pca, odd, 1, nullptr));

  Points g = Points::Zero(odd.offsets.rows(), 3);
  const double scale = 0.7;
  strand_pca_prior(pca, odd, scale, &g);
  for (Eigen::Index i = 0; i < odd.offsets.size(); i += 7) {
    StrandParam a = odd, b = odd;
    const double h = 1e-7;
    a.offsets.data()[i] += h;
    b.offsets.data()[i] -= h;
    const double fd =
        scale * (strand_pca_prior(pca, a, 1, nullptr) - strand_pca_prior(pca, b, 1, nullptr)) /
        (2 * h);
    EXPECT_NEAR(g.data()[i], fd, 1e-4 * std::max(1.0, std::abs(fd))) << i;
  }
}

TEST(StrandPca, RejectsBadInput) {
  const StrandParam examples = two_mode_strands(5, 6, 1e-4, 1);
  EXPECT_THROW(fit_strand_pca(examples, 0), std::invalid_argument);
  EXPECT_THROW(fit_strand_pca(examples, 16), std::invalid_argument);
  EXPECT_THROW(fit_strand_pca(two_mode_strands(1, 6, 0, 1), 1), std::invalid_argument);
  const StrandPca pca = fit_strand_pca(examples, 2);
  const StrandParam other = two_mode_strands(3, 8, 1e-4, 1);
  EXPECT_THROW(strand_pca_prior(pca, other, 1, nullptr), std::invalid_argument);
  EXPECT_THROW(pca_encode(pca, other), std::invalid_argument);
}

}  // namespace
}  // namespace ss::fit
