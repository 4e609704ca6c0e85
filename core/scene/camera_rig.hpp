#pragma once
// CameraRig payload: calibrated cameras as COLMAP defines them. Extrinsics map world to camera
// (x_cam = R * x_world + t); the camera looks down +z with y down and x right in the image.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ss {

enum class CameraModel { SimplePinhole, Pinhole, SimpleRadial, Radial, OpenCV };
const char* camera_model_name(CameraModel model);
// The model whose COLMAP name (as camera_model_name gives it, e.g. "OPENCV") is `name`; nullopt
// for any other name, including COLMAP models Camera cannot represent.
std::optional<CameraModel> camera_model_from_name(std::string_view name);
// Number of COLMAP parameters of the model: the focal length(s) and principal point followed by
// the distortion coefficients (SIMPLE_PINHOLE 3, PINHOLE 4, SIMPLE_RADIAL 4, RADIAL 5, OPENCV 8).
int camera_model_param_count(CameraModel model);
// Number of those that are distortion coefficients, the size Camera::distortion must have.
int camera_model_distortion_count(CameraModel model);

struct Camera {
  std::string name;
  CameraModel model = CameraModel::Pinhole;
  int width = 0, height = 0;              // image size in pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels; cx, cy measured from the top-left pixel corner
  std::vector<double> distortion;         // model-specific (k1 / k1 k2 / k1 k2 p1 p2)
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // world-to-camera
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();         // world-to-camera
  std::string image_path;                                        // empty when the rig has no images
  std::string mask_path;

  // Camera centre in world coordinates: -R^T t.
  Eigen::Vector3d center() const;
  // Projects a world point to pixel coordinates (no distortion); z <= 0 gives NaN.
  Eigen::Vector2d project(const Eigen::Vector3d& world) const;
};

struct CameraRigData {
  std::vector<Camera> cameras;
};

}  // namespace ss
