#include "render/scene_bounds.hpp"

namespace ss {

namespace {
void extend_transformed(Bounds& b, const Eigen::Matrix4f& m, const Eigen::Vector3f& p) {
  b.extend((m * p.homogeneous()).head<3>());
}
}  // namespace

Bounds node_bounds(const Scene& scene, NodeId id) {
  Bounds local;
  const Node* node = scene.find(id);
  if (!node) return local;
  if (auto mesh = node->as<MeshData>()) {
    for (const auto vh : mesh->mesh.vertices()) {
      const auto& p = mesh->mesh.point(vh);
      local.extend(Eigen::Vector3f(p[0], p[1], p[2]));
    }
  } else if (auto set = node->as<StrandSetData>()) {
    if (set->positions.rows() > 0) {
      local.extend(set->positions.colwise().minCoeff().transpose().eval());
      local.extend(set->positions.colwise().maxCoeff().transpose().eval());
    }
  } else if (auto guides = node->as<GuideSetData>()) {
    if (guides->curves.positions.rows() > 0) {
      local.extend(guides->curves.positions.colwise().minCoeff().transpose().eval());
      local.extend(guides->curves.positions.colwise().maxCoeff().transpose().eval());
    }
  } else if (auto rig = node->as<CameraRigData>()) {
    for (const Camera& c : rig->cameras) local.extend(c.center().cast<float>().eval());
  }
  if (local.empty()) return local;
  const Eigen::Matrix4f m = scene.world_matrix(id);
  Bounds world;
  for (int corner = 0; corner < 8; ++corner)
    extend_transformed(
        world, m,
        {(corner & 1) ? local.max.x() : local.min.x(), (corner & 2) ? local.max.y() : local.min.y(),
         (corner & 4) ? local.max.z() : local.min.z()});
  return world;
}

Bounds scene_bounds(const Scene& scene, bool visible_only) {
  Bounds b;
  for (NodeId id : scene.order()) {
    const Node& node = *scene.find(id);
    if (visible_only && (!node.visible || node.kind == NodeKind::CameraRig)) continue;
    b.extend(node_bounds(scene, id));
  }
  return b;
}

}  // namespace ss
