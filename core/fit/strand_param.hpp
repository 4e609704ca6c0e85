#pragma once
// The unknowns of a strand fit (seed 000 §1.2, eq. 2): roots fixed on the scalp, L points per
// strand, and per-segment offsets d_j = p_{j+1} - p_j expressed in each strand's root frame, so
// p_l = root + F sum_{j<l} d_j. Metres, right-handed, y up. Positions are double so that
// gradients can be checked against finite differences.
#include "core/groom/fibre_interpolation.hpp"
#include "core/scene/strand_set.hpp"

#include <Eigen/Core>
#include <vector>

namespace ss::fit {

using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct StrandParam {
  int points = 100;                     // L, points per strand (>= 2)
  Points roots;                         // S x 3, on the scalp, never optimised
  std::vector<Eigen::Matrix3d> frames;  // S root frames, columns tangent, bitangent, normal
  Points offsets;                       // S * (L - 1) x 3, segment offsets in the root frame
  std::size_t strand_count() const { return static_cast<std::size_t>(roots.rows()); }
  int segments() const { return points - 1; }
};

// Root frames (columns tangent, bitangent, normal) for roots with unit normals, the tangent taken
// from the scalp frame field (groom::root_frame). Throws std::invalid_argument when sizes differ.
std::vector<Eigen::Matrix3d> root_frames(const PointMatrix& roots, const PointMatrix& normals,
                                         const groom::ScalpFrameField& field);

// Parametrises `strands` with the given frames: every strand is resampled to `points` points
// evenly spaced in arc length (root and tip kept), then differenced and rotated into its frame.
// Throws std::invalid_argument for an invalid set, a frame count that differs from the strand
// count, points < 2, or a strand of fewer than two points or zero length.
StrandParam param_from_strands(const StrandSetData& strands,
                               const std::vector<Eigen::Matrix3d>& frames, int points);

// World positions (S * L x 3, strand after strand, root first) of the parametrisation.
void param_points(const StrandParam& param, Points* points);

// The chain rule through param_points: from dE/dp (S * L x 3) to dE/dd (S * (L - 1) x 3),
// dE/dd_j = F^T sum_{l > j} dE/dp_l (the roots are fixed, their gradient is dropped).
void param_offset_gradient(const StrandParam& param, const Points& point_gradient,
                           Points* offset_gradient);

// The strands as a StrandSetData (float positions, root normals = frame normals).
StrandSetData param_to_strands(const StrandParam& param);

// Mean segment length of the parametrisation, metres (0 for an empty one).
double mean_segment_length(const StrandParam& param);

}  // namespace ss::fit
