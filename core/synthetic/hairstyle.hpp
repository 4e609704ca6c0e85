#pragma once
// Synthetic hairstyles grown from the scalp of a head mesh: a combed-back flow on the head,
// gravity against stiffness along the strand, and a wave or helix around the grown centre line.
// Metres, y up.
#include "core/scene/mesh.hpp"
#include "core/scene/strand_set.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>

namespace ss::synthetic {

enum class HairPreset { Straight, Wavy, Curly };
// "straight", "wavy", "curly".
const char* hair_preset_name(HairPreset preset);
// Parses a name written by hair_preset_name; false (and *preset untouched) for unknown names.
bool parse_hair_preset(const std::string& name, HairPreset* preset);

struct HairParams {
  HairPreset preset = HairPreset::Straight;  // curl shape: none, planar wave or helix
  std::size_t strands = 10000;
  std::uint32_t points_per_strand = 100;
  float length = 0.28f;           // fibre (arc) length of a strand before collisions, metres
  float length_jitter = 0.15f;    // lengths are uniform in length * [1 - j, 1 + j]
  float gravity = 1.0f;           // multiple of earth gravity bending the strands
  float stiffness = 0.03f;        // bending length, metres: gravity turns a horizontal strand
                                  // by about gravity / stiffness radians per metre
  float root_lift = 0.2f;         // share of the scalp normal in the initial direction (volume)
  float comb = 2.0f;              // pull towards the combed-back flow while lying on the head
  float curl_radius = 0.0f;       // wave amplitude (wavy) or helix radius (curly), metres;
                                  // unused by the straight preset
  float curl_period = 0.05f;      // centre-line arc length of one wave or turn, metres
  float curl_jitter = 0.15f;      // relative per-strand variation of curl radius and period
  float curl_ramp = 0.03f;        // arc length over which the curl grows in from the root, metres
  float direction_noise = 0.12f;  // random tilt of the initial direction, radians
  float clearance = 0.0015f;  // every point but the root stays this far outside the head, metres
  Eigen::Vector3f color = Eigen::Vector3f(0.115f, 0.052f, 0.024f);  // linear RGB, mid brown
  float color_jitter = 0.1f;  // relative per-strand brightness variation
  std::uint64_t seed = 1;
  HeadParams head;  // the analytic head `head` was built from; strands collide with it
};

// The preset's default parameters (preset field set, seed 1, default head).
HairParams hair_params(HairPreset preset);

// Grows params.strands strands of exactly params.points_per_strand points. Roots are stratified
// samples of uniform area density over the faces of `head` whose three vertices are labelled
// Scalp; root_normals are the interpolated vertex normals there; colours vary slightly per strand.
// Strand s depends only on (params.seed, s), so the result is bit-identical for any thread count.
// Throws std::invalid_argument for bad parameters, a mesh without scalp faces, or a mesh that does
// not lie on the surface of params.head.
StrandSetData grow_hairstyle(const MeshData& head, const HairParams& params);

}  // namespace ss::synthetic
