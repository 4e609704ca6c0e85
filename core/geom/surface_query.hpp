#pragma once
// Ray picking, closest points, inside/outside and signed distance against a set of triangle
// meshes, through an Embree 3 scene. World coordinates, metres.
//
// Meshes are keyed by payload pointer and transform: set_meshes() rebuilds only the geometry of
// entries that changed, so a caller can mirror the scene graph (immutable payloads, new pointer
// on every edit) every frame for the price of a pointer comparison per mesh. Queries are const
// and thread-safe (any number of threads may query while nobody calls set_meshes or sync).
#include "core/scene/mesh.hpp"
#include "core/scene/scene.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace ss::geom {

// One mesh of a SurfaceQuery.
struct SurfaceMesh {
  std::shared_ptr<const MeshData> mesh;
  Eigen::Matrix4f transform = Eigen::Matrix4f::Identity();  // mesh to world coordinates
  std::uint64_t tag = 0;  // the caller's id for the mesh (sync() uses the node id)
};

// A point on one of the meshes.
struct SurfaceHit {
  int mesh = -1;  // index into the meshes given to set_meshes(), -1 when nothing was found
  std::uint64_t tag = 0;
  int face = -1;                                            // face index in that mesh
  Eigen::Vector3f barycentric = Eigen::Vector3f::Zero();    // weights of the face's corners
  Eigen::Vector3f point = Eigen::Vector3f::Zero();          // world position
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();         // unit face normal (world), the side
                                                            // the corners turn counter-clockwise
  float distance = std::numeric_limits<float>::infinity();  // from the ray origin or query point
  bool valid() const { return face >= 0; }
};

// Where a ray crosses a mesh.
struct SurfaceCrossing {
  float distance = 0;  // along the (normalised) ray direction, metres
  int mesh = -1;
  int face = -1;
};

// The visible (or all) Mesh nodes of `scene` with their world matrices, tagged with node ids.
std::vector<SurfaceMesh> scene_surfaces(const Scene& scene, bool visible_only = true);

class SurfaceQuery {
 public:
  SurfaceQuery();
  explicit SurfaceQuery(std::vector<SurfaceMesh> meshes);
  ~SurfaceQuery();
  // A moved-from query may only be assigned to or destroyed.
  SurfaceQuery(SurfaceQuery&&) noexcept;
  SurfaceQuery& operator=(SurfaceQuery&&) noexcept;
  SurfaceQuery(const SurfaceQuery&) = delete;
  SurfaceQuery& operator=(const SurfaceQuery&) = delete;

  // Replaces the mesh list. Entries whose payload pointer and transform match a current entry
  // keep its Embree geometry; the others are built (vertices transformed to world space), and
  // geometry no longer listed is released. Returns the number of meshes built. Null or empty
  // meshes are kept in the list (so indices match) but never hit. Throws std::invalid_argument
  // for non-finite vertices or transforms, std::runtime_error when Embree fails.
  std::size_t set_meshes(std::vector<SurfaceMesh> meshes);
  // set_meshes(scene_surfaces(scene, visible_only)).
  std::size_t sync(const Scene& scene, bool visible_only = true);

  std::size_t mesh_count() const;
  const SurfaceMesh& mesh(std::size_t index) const;
  // True when mesh `index` is closed (every edge has a face on both sides), so that it has an
  // inside. Only closed meshes take part in inside() and in the sign of signed_distance().
  bool is_closed(std::size_t index) const;

  // First surface along the ray from `origin` in `direction` (normalised here) within
  // max_distance metres; distance is measured from the origin. Both sides of faces are hit.
  SurfaceHit pick(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                  float max_distance = std::numeric_limits<float>::infinity()) const;
  // Closest surface point to p within max_distance (Embree point query with an exact
  // point-triangle test per candidate); invalid when nothing is that close.
  SurfaceHit closest_point(const Eigen::Vector3f& p,
                           float max_distance = std::numeric_limits<float>::infinity()) const;
  // Every crossing of the ray with the meshes (all of them, or only mesh `only_mesh`), sorted by
  // distance, each face at most once.
  std::vector<SurfaceCrossing> crossings(
      const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
      float max_distance = std::numeric_limits<float>::infinity(), int only_mesh = -1) const;
  // True when p is inside closed mesh `index`: odd crossing parity, by the majority of three rays
  // in fixed, well-separated directions (a ray through an edge or a vertex may miscount; two
  // rarely do at once).
  bool inside(const Eigen::Vector3f& p, std::size_t index) const;
  // True when p is inside any closed mesh.
  bool inside(const Eigen::Vector3f& p) const;
  // Distance to the closest surface, negative when p is inside a closed mesh; +infinity when
  // there are no faces.
  float signed_distance(const Eigen::Vector3f& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ss::geom
