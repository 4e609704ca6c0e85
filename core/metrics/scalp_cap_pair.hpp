#pragma once
// A synthetic ground truth and an imperfect prediction of it, to measure and test the strand
// metrics on the workload a fit in progress gives: dense hair grown on a spherical scalp cap,
// and the same strands resampled, jittered and partly offset. Metres, y up. Deterministic for
// a given seed, whatever the thread count.
#include "core/scene/strand_set.hpp"

#include <cstdint>

namespace ss {

struct ScalpCapParams {
  std::size_t strands = 50000;
  std::uint32_t points_per_strand = 100;
  double head_radius_m = 0.1;     // sphere the cap lies on, centred at the origin
  double cap_angle_deg = 90.0;    // the cap: polar angle from +y up to this (628 cm²: 50k
                                  // strands are 80 per cm², 100k about real hair's 160)
  double length_m = 0.25;         // arc length of every strand
  double layer_m = 0.02;          // strands rest on shells up to this far above the head
  double bend_per_m = 12.0;       // how fast gravity turns a strand downwards, radians per metre
  double direction_noise = 0.05;  // random turn per step, radians per sqrt(step / 2.5 mm)
  std::uint64_t seed = 1;
};

// params.strands strands of params.points_per_strand points (>= 2), roots uniform in area over
// the cap, each strand leaving the scalp combed back and falling under gravity over the head.
// Strand s depends only on (seed, s). Throws std::invalid_argument for points_per_strand < 2.
StrandSetData grow_scalp_cap(const ScalpCapParams& params);

struct PerturbParams {
  std::uint32_t points_per_strand = 80;  // every strand resampled to this many points first
  double noise_m = 0.0015;               // Gaussian noise per coordinate, standard deviation
  double offset_fraction = 0.2;          // share of strands moved as a whole
  double offset_m = 0.005;               // distance they move, in a random direction
  std::uint64_t seed = 2;
};

// `truth` as a fit might predict it: resampled (resample_strands), then every point moved by
// noise and the strands drawn with probability offset_fraction shifted rigidly by offset_m.
// Strand s depends only on (seed, s).
StrandSetData perturb_strands(const StrandSetData& truth, const PerturbParams& params);

}  // namespace ss
