#pragma once
// Rigid-plus-scale transform of a scene node relative to its parent (metres, right-handed, y up).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ss {

struct Transform {
  Eigen::Vector3f translation = Eigen::Vector3f::Zero();
  Eigen::Quaternionf rotation = Eigen::Quaternionf::Identity();
  Eigen::Vector3f scale = Eigen::Vector3f::Ones();

  // 4x4 matrix mapping local coordinates to parent coordinates: T * R * S.
  Eigen::Matrix4f matrix() const;
  bool operator==(const Transform& other) const;
};

}  // namespace ss
