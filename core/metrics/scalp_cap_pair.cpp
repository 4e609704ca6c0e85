#include "core/metrics/scalp_cap_pair.hpp"

#include "core/metrics/resample.hpp"
#include "core/synthetic/random.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>

namespace ss {

namespace {

// A standard normal number (Box-Muller on the bit-exact uniforms).
double gaussian(synthetic::Rng& rng) {
  const double u = 1.0 - rng.uniform_double();  // (0, 1]
  const double v = rng.uniform_double();
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * v);
}

Eigen::Vector3d random_unit(synthetic::Rng& rng) {
  const double z = 2.0 * rng.uniform_double() - 1.0;
  const double phi = 2.0 * M_PI * rng.uniform_double();
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {s * std::cos(phi), s * std::sin(phi), z};
}

// Fills the points of one strand: combed back from the root, turned downwards by gravity, kept
// on or above its shell around the head.
void grow_strand(const ScalpCapParams& p, std::uint64_t s, Eigen::Ref<PointMatrix> out) {
  synthetic::Rng rng(p.seed, s);
  const double cos_max = std::cos(p.cap_angle_deg * M_PI / 180.0);
  const double cos_t = 1.0 - (1.0 - cos_max) * rng.uniform_double();  // uniform in area
  const double phi = 2.0 * M_PI * rng.uniform_double();
  const double sin_t = std::sqrt(std::max(0.0, 1.0 - cos_t * cos_t));
  const Eigen::Vector3d normal(sin_t * std::cos(phi), cos_t, sin_t * std::sin(phi));
  const double shell = p.head_radius_m + p.layer_m * rng.uniform_double();

  // Combed back and down, lifted a little off the scalp, with a random tilt.
  Eigen::Vector3d comb = Eigen::Vector3d(0.0, -0.5, -1.0);
  comb -= comb.dot(normal) * normal;
  Eigen::Vector3d dir = (comb.normalized() + 0.3 * normal + 0.2 * random_unit(rng)).normalized();
  Eigen::Vector3d pos = p.head_radius_m * normal;

  const double step = p.length_m / (p.points_per_strand - 1);
  const double noise = p.direction_noise * std::sqrt(step / 0.0025);
  out.row(0) = pos.cast<float>().transpose();
  for (Eigen::Index i = 1; i < out.rows(); ++i) {
    dir += p.bend_per_m * step * Eigen::Vector3d(0.0, -1.0, 0.0) + noise * random_unit(rng);
    dir.normalize();
    pos += step * dir;
    // Above the shell's radius the strand is free; inside it, it slides along the shell.
    if (const double r = pos.norm(); r < shell) {
      const Eigen::Vector3d n = pos / r;
      pos = shell * n;
      if (dir.dot(n) < 0.0) dir = (dir - dir.dot(n) * n).normalized();
    }
    out.row(i) = pos.cast<float>().transpose();
  }
}

}  // namespace

StrandSetData grow_scalp_cap(const ScalpCapParams& params) {
  if (params.points_per_strand < 2)
    throw std::invalid_argument("grow_scalp_cap: points_per_strand must be >= 2");
  StrandSetData out = StrandSetData::uniform(params.strands, params.points_per_strand);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, params.strands), [&](const auto& range) {
    for (std::size_t s = range.begin(); s != range.end(); ++s)
      grow_strand(params, s, out.positions.middleRows(out.offsets[s], params.points_per_strand));
  });
  return out;
}

StrandSetData perturb_strands(const StrandSetData& truth, const PerturbParams& params) {
  StrandSetData out = resample_strands(truth, params.points_per_strand);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, out.strand_count()), [&](const auto& range) {
    for (std::size_t s = range.begin(); s != range.end(); ++s) {
      synthetic::Rng rng(params.seed, s);
      Eigen::Vector3d shift = Eigen::Vector3d::Zero();
      if (rng.uniform_double() < params.offset_fraction) shift = params.offset_m * random_unit(rng);
      for (std::uint32_t i = out.offsets[s]; i < out.offsets[s + 1]; ++i) {
        const Eigen::Vector3d jitter(gaussian(rng), gaussian(rng), gaussian(rng));
        const Eigen::Vector3d moved =
            out.positions.row(i).transpose().cast<double>() + shift + params.noise_m * jitter;
        out.positions.row(i) = moved.cast<float>().transpose();
      }
    }
  });
  return out;
}

}  // namespace ss
