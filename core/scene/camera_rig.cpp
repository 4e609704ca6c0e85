#include "core/scene/camera_rig.hpp"

#include <limits>

namespace ss {

const char* camera_model_name(CameraModel model) {
  switch (model) {
    case CameraModel::SimplePinhole:
      return "SIMPLE_PINHOLE";
    case CameraModel::Pinhole:
      return "PINHOLE";
    case CameraModel::SimpleRadial:
      return "SIMPLE_RADIAL";
    case CameraModel::Radial:
      return "RADIAL";
    case CameraModel::OpenCV:
      return "OPENCV";
  }
  return "UNKNOWN";
}

Eigen::Vector3d Camera::center() const {
  return -(rotation.normalized().toRotationMatrix().transpose() * translation);
}

Eigen::Vector2d Camera::project(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d c = rotation.normalized() * world + translation;
  if (c.z() <= 0) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return {fx * c.x() / c.z() + cx, fy * c.y() / c.z() + cy};
}

}  // namespace ss
