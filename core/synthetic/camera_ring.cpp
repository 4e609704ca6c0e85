#include "core/synthetic/camera_ring.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace ss::synthetic {

CameraRigData make_camera_ring(int count, double radius, double elevation, Eigen::Vector3d target,
                               int width, int height, double fov_x) {
  if (count < 1 || count > 100000)
    throw std::invalid_argument("make_camera_ring: count " + std::to_string(count) +
                                " outside [1, 100000]");
  if (!(std::isfinite(radius) && radius > 0))
    throw std::invalid_argument("make_camera_ring: radius must be positive and finite");
  if (!std::isfinite(elevation) || !target.allFinite())
    throw std::invalid_argument("make_camera_ring: elevation and target must be finite");
  if (width < 1 || height < 1)
    throw std::invalid_argument("make_camera_ring: image size must be at least 1 x 1 pixels");
  if (!(std::isfinite(fov_x) && fov_x > 0 && fov_x < M_PI))
    throw std::invalid_argument("make_camera_ring: fov_x must be in (0, pi) radians");

  const double f = 0.5 * width / std::tan(0.5 * fov_x);
  const int digits = count > 100 ? static_cast<int>(std::to_string(count - 1).size()) : 2;
  CameraRigData rig;
  rig.cameras.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const double a = 2.0 * M_PI * i / count;
    const Eigen::Vector3d centre =
        target + Eigen::Vector3d(radius * std::sin(a), elevation, radius * std::cos(a));
    // Camera axes in world coordinates: z forward, x right, y down in the image.
    const Eigen::Vector3d z = (target - centre).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitY()).normalized();
    const Eigen::Vector3d y = z.cross(x);
    Eigen::Matrix3d r;
    r.row(0) = x.transpose();
    r.row(1) = y.transpose();
    r.row(2) = z.transpose();

    Camera cam;
    char name[32];
    std::snprintf(name, sizeof name, "cam_%0*d", digits, i);
    cam.name = name;
    cam.model = CameraModel::Pinhole;
    cam.width = width;
    cam.height = height;
    cam.fx = cam.fy = f;
    cam.cx = 0.5 * width;
    cam.cy = 0.5 * height;
    cam.rotation = Eigen::Quaterniond(r).normalized();
    cam.translation = -(r * centre);
    rig.cameras.push_back(std::move(cam));
  }
  return rig;
}

}  // namespace ss::synthetic
