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

std::optional<CameraModel> camera_model_from_name(std::string_view name) {
  for (CameraModel m : {CameraModel::SimplePinhole, CameraModel::Pinhole, CameraModel::SimpleRadial,
                        CameraModel::Radial, CameraModel::OpenCV})
    if (name == camera_model_name(m)) return m;
  return std::nullopt;
}

int camera_model_param_count(CameraModel model) {
  switch (model) {
    case CameraModel::SimplePinhole:
      return 3;
    case CameraModel::Pinhole:
      return 4;
    case CameraModel::SimpleRadial:
      return 4;
    case CameraModel::Radial:
      return 5;
    case CameraModel::OpenCV:
      return 8;
  }
  return 0;
}

int camera_model_distortion_count(CameraModel model) {
  switch (model) {
    case CameraModel::SimplePinhole:
    case CameraModel::Pinhole:
      return 0;
    case CameraModel::SimpleRadial:
      return 1;
    case CameraModel::Radial:
      return 2;
    case CameraModel::OpenCV:
      return 4;
  }
  return 0;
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
