#include "core/scene/transform.hpp"

namespace ss {

Eigen::Matrix4f Transform::matrix() const {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() = rotation.normalized().toRotationMatrix() * scale.asDiagonal();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

bool Transform::operator==(const Transform& other) const {
  return translation == other.translation && rotation.coeffs() == other.rotation.coeffs() &&
         scale == other.scale;
}

}  // namespace ss
