#pragma once
// Laplacian surface editing (Sorkine et al. 2004, linear form): move some vertices of a mesh
// towards target positions while the rest follows smoothly and the surface keeps its detail.
// Metres.
#include "core/scene/mesh.hpp"

#include <Eigen/Core>

#include <vector>

namespace ss::geom {

// Vertex `vertex` should move to `position`, with `weight` (> 0) against the detail term.
struct DeformTarget {
  int vertex = 0;
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  float weight = 1;
};

// New positions of every vertex of `mesh` minimising
//   stiffness * sum_i |L(x)_i - L(x0)_i|^2 + sum_targets weight * |x_v - position|^2
// with L the uniform (umbrella) Laplacian of the mesh's connectivity and x0 its current
// positions, by one sparse Cholesky factorisation shared by x, y and z. The differential
// coordinates are kept as they are (not rotated), so the result is meant for deformations
// that are small after a rigid or similarity alignment. Vertices of a component without any
// target keep their positions. Throws std::invalid_argument for a target naming a vertex out of
// range, a non-finite target or weight <= 0, stiffness <= 0; std::runtime_error when the
// factorisation fails.
std::vector<Eigen::Vector3f> laplacian_deform(const TriMesh& mesh,
                                              const std::vector<DeformTarget>& targets,
                                              double stiffness = 1.0);

}  // namespace ss::geom
