#include "core/dynamics/animation_source.hpp"

#include "core/scene/world_space.hpp"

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
  s.hair = strands_in_world(*hair.as<StrandSetData>(), scene.world_matrix(s.hair_node));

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
          collider_from_mesh(mesh_in_world(*m, scene.world_matrix(id)), lo, hi, collider_options));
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
