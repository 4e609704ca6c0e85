#pragma once
// Closest-point correspondences between two view meshes placed in a common frame, the pairs
// both ICP (seed 002 §7) and the distance energy (eq. 5) are built on.
#include "core/scan/view_mesh.hpp"

#include <Eigen/Geometry>

#include <memory>
#include <vector>

namespace ss::scan {

struct CorrespondenceOptions {
  float max_distance = 0.05f;     // metres; farther pairs are rejected
  float max_normal_angle = 1.0f;  // radians between the two normals; larger are rejected
  bool reject_boundary = true;    // drop pairs whose target vertex lies on the mesh border
  bool skip_hair_source = false;  // ignore source vertices labelled hair (initial registration)
  bool skip_hair_target = false;  // ignore target vertices labelled hair
};

struct Correspondence {
  int source = 0;      // vertex of the source mesh
  int target = 0;      // vertex of the target mesh
  float distance = 0;  // metres, in the common frame
};

// A k-d tree over the vertices of one view mesh in the common frame (its points mapped by
// `to_common`), built once and queried by many sources.
class MeshPointIndex {
 public:
  MeshPointIndex(const ViewMesh& mesh, const Eigen::Isometry3d& to_common);
  ~MeshPointIndex();
  MeshPointIndex(const MeshPointIndex&) = delete;
  MeshPointIndex& operator=(const MeshPointIndex&) = delete;

  const ViewMesh& mesh() const;
  const Eigen::Isometry3d& to_common() const;
  // Vertex positions and normals of the mesh in the common frame.
  const std::vector<Eigen::Vector3f>& points() const;
  const std::vector<Eigen::Vector3f>& normals() const;
  // Per vertex, 1 when it lies on the border of the mesh (an edge used by one triangle).
  const std::vector<std::uint8_t>& boundary() const;
  // Index of the vertex closest to p (common frame) and its squared distance; -1 when empty.
  int nearest(const Eigen::Vector3f& p, float* squared_distance = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// For every vertex of `source` (placed by source_to_common), its nearest vertex of the indexed
// target, kept when the options accept the pair. Sorted by source vertex; deterministic for any
// thread count.
std::vector<Correspondence> find_correspondences(const ViewMesh& source,
                                                 const Eigen::Isometry3d& source_to_common,
                                                 const MeshPointIndex& target,
                                                 const CorrespondenceOptions& options = {});

}  // namespace ss::scan
