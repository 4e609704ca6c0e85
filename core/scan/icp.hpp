#pragma once
// Rigid point-to-plane ICP of one view mesh onto another (seed 002 §7).
#include "core/scan/correspondence.hpp"
#include "core/scan/view_mesh.hpp"

#include <Eigen/Geometry>

namespace ss::scan {

struct IcpOptions {
  // Pair search; skip_hair_source / skip_hair_target restrict ICP to the non-hair surface.
  CorrespondenceOptions correspondence{};
  int max_iterations = 40;
  // Only the closest trim_fraction of the pairs (by point-to-point distance) enter each step:
  // partially overlapping views pair their non-overlapping parts with the border of the other.
  float trim_fraction = 0.85f;
  float huber_delta = 0.004f;  // metres of point-to-plane residual where Huber weighting starts
  // After each step the search radius becomes max(min_distance, shrink_factor * rms), never above
  // correspondence.max_distance: a coarse initial pose needs the full radius only at first.
  float shrink_factor = 4.0f;
  float min_distance = 0.01f;
  int min_pairs = 30;
  double translation_tolerance = 1e-5;  // metres; converged when a step moves less than this
  double rotation_tolerance = 1e-5;     // radians, and rotates less than this
};

struct IcpResult {
  Eigen::Isometry3d source_to_common = Eigen::Isometry3d::Identity();
  double rms = 0;  // metres, point-to-plane residual over the kept pairs at the final pose
  int pairs = 0;   // kept pairs at the final pose
  int iterations = 0;
  bool converged = false;  // the step fell below the tolerances before max_iterations
};

// Moves `source` (starting at initial_source_to_common) so that its vertices lie on the target's
// tangent planes: each iteration pairs every source vertex with its nearest target vertex
// (find_correspondences), keeps the trimmed set, and solves the linearised, Huber-weighted
// point-to-plane least squares for a small rotation and translation in the common frame. With
// fewer than min_pairs pairs it stops, returning the last pose with converged = false.
IcpResult icp_point_to_plane(const ViewMesh& source,
                             const Eigen::Isometry3d& initial_source_to_common,
                             const MeshPointIndex& target, const IcpOptions& options = {});

}  // namespace ss::scan
