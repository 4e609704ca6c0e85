#pragma once
// Where a strand fit starts, never from a ground truth: `groom` is the generic groom (the
// FibreGenerator's fibres from straight guides along a blend of scalp normal and gravity);
// `grow` grows strands from the same roots through the hair volume, following the direction
// the orientation maps agree on. Metres, y up.
#include "core/fit/fit_problem.hpp"
#include "core/fit/strand_param.hpp"
#include "core/scene/mesh.hpp"

#include <Eigen/Core>
#include <cstdint>

namespace ss::fit {

struct InitOptions {
  std::size_t strands = 10000;  // roots on the scalp
  int points = 100;             // L
  float length = 0.25f;         // strand length, metres
  std::size_t guides = 64;      // groom: straight guides on the scalp
  float gravity = 0.7f;         // groom: guide direction = normalize(normal + gravity * down)
  std::uint64_t seed = 1;       // root sampling
  RegionLabel scalp_label = RegionLabel::Scalp;
  Eigen::Vector3f face_direction = Eigen::Vector3f::UnitZ();  // frame-field pole (hairless)
  Eigen::Vector3f up = Eigen::Vector3f::UnitY();
  // grow: share of the map direction taken at every step (the rest keeps the strand's
  // direction), the pull down per step where no view sees the strand, and how far inside the
  // volume's boundary points are kept (metres).
  float follow = 0.5f;
  float droop = 0.05f;
  float inset = 0.003f;
  double visibility_tolerance = 0.015;  // as VisibilityOptions::tolerance
};

// The generic groom on the labelled scalp of `head`. Throws std::invalid_argument for a mesh
// without labels or scalp faces ("empty scalp"), strands outside [1, 4,000,000], points < 2 or
// a non-positive length.
StrandParam init_groom(const MeshData& head, const InitOptions& options = {});

// Strands grown from the groom's roots inside problem.volume along the maps' direction. The
// same errors as init_groom.
StrandParam init_grow(const FitProblem& problem, const MeshData& head,
                      const InitOptions& options = {});

}  // namespace ss::fit
