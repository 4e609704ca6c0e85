#pragma once
// How far a reconstructed surface lies from a known true surface: the one-way distance from the
// result to the truth, area-weighted over the result, overall and where the truth is hair.
#include "core/scene/mesh.hpp"

#include <Eigen/Geometry>

namespace ss::scan {

struct SurfaceErrorStats {
  double mean_m = 0;   // area-weighted mean distance, metres
  double p95_m = 0;    // area-weighted 95th percentile, metres
  double area_m2 = 0;  // area of the result this covers
};

struct SurfaceError {
  SurfaceErrorStats all;
  SurfaceErrorStats hair;  // result points whose closest true point is labelled Hair
};

// Distances from `result` (mapped by result_to_truth into the truth's frame) to the closed or
// open mesh `truth`. Every result vertex stands for a third of the area of its faces and is
// measured to its closest point on the truth; that point's label (the face's corner nearest to
// it) decides whether it counts as hair. Deterministic for any thread count. Throws
// std::invalid_argument for an empty result or truth, or a truth without labels when it is
// needed for the hair statistics (then `hair` is left zero instead of throwing when
// require_hair_labels is false).
SurfaceError surface_error(const MeshData& result, const Eigen::Isometry3d& result_to_truth,
                           const MeshData& truth, bool require_hair_labels = false);

}  // namespace ss::scan
