#include "core/dynamics/animation_source.hpp"

#include <algorithm>
#include <stdexcept>

namespace ss::dynamics {

namespace {

std::size_t strands_of(const Scene& scene, NodeId id) {
  const Node* n = scene.find(id);
  if (!n || n->kind != NodeKind::StrandSet) return 0;
  const auto s = n->as<StrandSetData>();
  return s ? s->strand_count() : 0;
}

StrandSetData to_world(const StrandSetData& local, const Eigen::Matrix4f& m) {
  StrandSetData out = local;
  if (m.isIdentity()) return out;
  const Eigen::Matrix3f a = m.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = m.topRightCorner<3, 1>();
  for (Eigen::Index i = 0; i < out.positions.rows(); ++i)
    out.positions.row(i) = (a * local.positions.row(i).transpose() + t).transpose();
  for (Eigen::Index i = 0; i < out.root_normals.rows(); ++i)
    out.root_normals.row(i) = (a * local.root_normals.row(i).transpose()).normalized().transpose();
  return out;
}

MeshData mesh_to_world(const MeshData& local, const Eigen::Matrix4f& m) {
  MeshData placed = local;
  if (m.isIdentity()) return placed;
  for (const auto vh : placed.mesh.vertices()) {
    const auto& q = placed.mesh.point(vh);
    const Eigen::Vector3f p =
        m.topLeftCorner<3, 3>() * Eigen::Vector3f(q[0], q[1], q[2]) + m.topRightCorner<3, 1>();
    placed.mesh.set_point(vh, OpenMesh::Vec3f(p.x(), p.y(), p.z()));
  }
  return placed;
}

}  // namespace

NodeId pick_animated_strands(const Scene& scene, NodeId preferred) {
  if (strands_of(scene, preferred) > 0) return preferred;
  NodeId best_visible = 0, best_any = 0;
  std::size_t visible_count = 0, any_count = 0;
  for (NodeId id : scene.nodes_of_kind(NodeKind::StrandSet)) {
    const std::size_t n = strands_of(scene, id);
    if (n > any_count) any_count = n, best_any = id;
    if (scene.find(id)->visible && n > visible_count) visible_count = n, best_visible = id;
  }
  return best_visible ? best_visible : best_any;
}

AnimationSource animation_source(const Scene& scene, NodeId preferred,
                                 const ColliderOptions& collider_options) {
  AnimationSource s;
  s.hair_node = pick_animated_strands(scene, preferred);
  if (!s.hair_node) throw std::runtime_error("the scene has no strand set with strands to animate");
  const Node& hair = *scene.find(s.hair_node);
  s.hair = to_world(*hair.as<StrandSetData>(), scene.world_matrix(s.hair_node));

  std::vector<NodeId> meshes = scene.nodes_of_kind(NodeKind::Mesh);
  std::stable_partition(meshes.begin(), meshes.end(), [&](NodeId id) {
    const auto m = scene.find(id)->as<MeshData>();
    return m && m->has_labels() && m->count_label(RegionLabel::Scalp) > 0;
  });
  Eigen::Vector3f lo, hi;
  strand_reach_box(s.hair, &lo, &hi);
  for (NodeId id : meshes) {
    const Node* n = scene.find(id);
    const auto m = n->as<MeshData>();
    if (!m || m->mesh.n_faces() == 0) continue;
    s.head_meshes.push_back(id);
    if (s.collider) continue;
    try {
      s.collider = std::make_shared<BodyCollider>(
          collider_from_mesh(mesh_to_world(*m, scene.world_matrix(id)), lo, hi, collider_options));
      s.collider_note = "mesh '" + n->name + "'";
      s.collider_node = id;
    } catch (const std::invalid_argument& e) {
      s.notes.push_back("mesh '" + n->name + "' cannot be a collider: " + e.what());
    }
  }
  if (!s.collider)
    s.collider_note = "nothing (the scene has no closed mesh: the hair collides with nothing)";
  if (const Node* t = scene.first_of_kind(NodeKind::PoseTrack))
    if (const auto d = t->as<PoseTrackData>()) s.track = *d;
  return s;
}

}  // namespace ss::dynamics
