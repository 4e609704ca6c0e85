#pragma once
// Payloads carried into world coordinates by a node's world matrix (Scene::world_matrix).
#include "core/scene/mesh.hpp"
#include "core/scene/strand_set.hpp"

#include <Eigen/Core>

namespace ss {

// The strands with positions moved by `m` and root normals turned (and renormalised) by it.
StrandSetData strands_in_world(const StrandSetData& local, const Eigen::Matrix4f& m);

// The mesh with its vertices moved by `m` and normals recomputed.
MeshData mesh_in_world(const MeshData& local, const Eigen::Matrix4f& m);

}  // namespace ss
