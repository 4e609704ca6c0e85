#pragma once
// View cameras for the viewport: an orbit camera driven by the mouse, and the matrices a renderer
// needs. OpenGL conventions inside (camera looks down -z, y up, clip z in [-1, 1]).
#include "core/scene/camera_rig.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ss {

struct Ray {
  Eigen::Vector3f origin;
  Eigen::Vector3f direction;  // unit length
};

struct Bounds {
  Eigen::Vector3f min = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f max = Eigen::Vector3f::Constant(-std::numeric_limits<float>::max());
  bool empty() const { return (min.array() > max.array()).any(); }
  void extend(const Eigen::Vector3f& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void extend(const Bounds& b) {
    if (!b.empty()) extend(b.min), extend(b.max);
  }
  Eigen::Vector3f center() const { return 0.5f * (min + max); }
  float radius() const { return empty() ? 0.f : 0.5f * (max - min).norm(); }
};

struct ViewCamera {
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();        // world -> eye
  Eigen::Matrix4f projection = Eigen::Matrix4f::Identity();  // eye -> clip
  Eigen::Vector3f eye = Eigen::Vector3f::Zero();             // camera centre, world
  int width = 1, height = 1;                                 // pixels
  float near_plane = 0.01f, far_plane = 100.f;

  // World-space ray through pixel (px, py), measured from the top-left corner, +y down.
  Ray pick_ray(float px, float py) const;
  // Pixel coordinates (top-left origin) of a world point; z of the result is the NDC depth.
  Eigen::Vector3f project(const Eigen::Vector3f& world) const;
};

// Perspective projection (OpenGL), vertical field of view in radians.
Eigen::Matrix4f perspective(float fov_y, float aspect, float near_plane, float far_plane);
Eigen::Matrix4f look_at(const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
                        const Eigen::Vector3f& up);

// Turntable orbit around a target: azimuth about +y (0 looks from +z towards -z), elevation above
// the xz plane, both radians; distance in metres.
struct OrbitCamera {
  Eigen::Vector3f target = Eigen::Vector3f::Zero();
  float azimuth = 0.f, elevation = 0.f, distance = 1.f;
  float fov_y = 0.7f;  // radians

  ViewCamera view(int width, int height) const;
  Eigen::Vector3f eye() const;
  // Mouse gestures in pixels of a viewport `height` pixels tall.
  void orbit(float dx_pixels, float dy_pixels);
  void pan(float dx_pixels, float dy_pixels, int height);
  void zoom(float wheel_steps);
  // Centres the target on `bounds` and backs off so the bounding sphere fills the view.
  void frame(const Bounds& bounds);
};

// The view through a calibrated rig camera, letterboxed into width x height: same centre of
// projection and focal length, principal point respected.
ViewCamera view_from_camera(const Camera& camera, int width, int height, float near_plane,
                            float far_plane);

}  // namespace ss
