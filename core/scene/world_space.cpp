#include "core/scene/world_space.hpp"

namespace ss {

StrandSetData strands_in_world(const StrandSetData& local, const Eigen::Matrix4f& m) {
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

MeshData mesh_in_world(const MeshData& local, const Eigen::Matrix4f& m) {
  MeshData placed = local;
  if (m.isIdentity()) return placed;
  for (const auto vh : placed.mesh.vertices()) {
    const auto& q = placed.mesh.point(vh);
    const Eigen::Vector3f p =
        m.topLeftCorner<3, 3>() * Eigen::Vector3f(q[0], q[1], q[2]) + m.topRightCorner<3, 1>();
    placed.mesh.set_point(vh, OpenMesh::Vec3f(p.x(), p.y(), p.z()));
  }
  placed.update_normals();
  return placed;
}

}  // namespace ss
