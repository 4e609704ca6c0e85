#include "render/view_camera.hpp"

#include <algorithm>
#include <cmath>

namespace ss {

Eigen::Matrix4f perspective(float fov_y, float aspect, float n, float f) {
  const float t = 1.f / std::tan(0.5f * fov_y);
  Eigen::Matrix4f m = Eigen::Matrix4f::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (f + n) / (n - f);
  m(2, 3) = 2.f * f * n / (n - f);
  m(3, 2) = -1.f;
  return m;
}

Eigen::Matrix4f look_at(const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
                        const Eigen::Vector3f& up) {
  const Eigen::Vector3f f = (target - eye).normalized();
  Eigen::Vector3f s = f.cross(up);
  if (s.squaredNorm() < 1e-12f) s = f.unitOrthogonal();
  s.normalize();
  const Eigen::Vector3f u = s.cross(f);
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.row(0).head<3>() = s;
  m.row(1).head<3>() = u;
  m.row(2).head<3>() = -f;
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Ray ViewCamera::pick_ray(float px, float py) const {
  const float x = 2.f * (px / static_cast<float>(width)) - 1.f;
  const float y = 1.f - 2.f * (py / static_cast<float>(height));
  const Eigen::Matrix4f inv = (projection * view).inverse();
  Eigen::Vector4f a = inv * Eigen::Vector4f(x, y, -1.f, 1.f);
  Eigen::Vector4f b = inv * Eigen::Vector4f(x, y, 1.f, 1.f);
  const Eigen::Vector3f pa = a.head<3>() / a.w(), pb = b.head<3>() / b.w();
  return {eye, (pb - pa).normalized()};
}

Eigen::Vector3f ViewCamera::project(const Eigen::Vector3f& world) const {
  const Eigen::Vector4f c = projection * view * world.homogeneous();
  const Eigen::Vector3f ndc = c.head<3>() / c.w();
  return {(ndc.x() + 1.f) * 0.5f * width, (1.f - ndc.y()) * 0.5f * height, ndc.z()};
}

Eigen::Vector3f OrbitCamera::eye() const {
  const Eigen::Vector3f dir(std::cos(elevation) * std::sin(azimuth), std::sin(elevation),
                            std::cos(elevation) * std::cos(azimuth));
  return target + distance * dir;
}

ViewCamera OrbitCamera::view(int width, int height) const {
  ViewCamera v;
  v.width = std::max(1, width);
  v.height = std::max(1, height);
  v.eye = eye();
  v.near_plane = std::max(1e-3f, distance * 0.01f);
  v.far_plane = distance * 100.f + 10.f;
  v.view = look_at(v.eye, target, Eigen::Vector3f::UnitY());
  v.projection =
      perspective(fov_y, static_cast<float>(v.width) / v.height, v.near_plane, v.far_plane);
  return v;
}

void OrbitCamera::orbit(float dx, float dy) {
  constexpr float kRadiansPerPixel = 0.008f;
  azimuth -= dx * kRadiansPerPixel;
  elevation = std::clamp(elevation + dy * kRadiansPerPixel, -1.55f, 1.55f);
}

void OrbitCamera::pan(float dx, float dy, int height) {
  const Eigen::Matrix4f v = look_at(eye(), target, Eigen::Vector3f::UnitY());
  const Eigen::Vector3f right = v.row(0).head<3>().transpose();
  const Eigen::Vector3f up = v.row(1).head<3>().transpose();
  // One pixel of motion moves the target by one pixel's worth of world at the target's depth.
  const float world_per_pixel = 2.f * distance * std::tan(0.5f * fov_y) / std::max(1, height);
  target += (-dx * right + dy * up) * world_per_pixel;
}

void OrbitCamera::zoom(float steps) {
  distance = std::clamp(distance * std::pow(0.88f, steps), 1e-3f, 1e4f);
}

void OrbitCamera::frame(const Bounds& bounds) {
  if (bounds.empty()) return;
  target = bounds.center();
  const float r = std::max(bounds.radius(), 1e-3f);
  distance = r / std::sin(0.5f * fov_y) * 1.05f;
}

ViewCamera view_from_camera(const Camera& camera, int width, int height, float n, float f) {
  ViewCamera v;
  v.width = std::max(1, width);
  v.height = std::max(1, height);
  v.near_plane = n;
  v.far_plane = f;
  // COLMAP camera (x right, y down, +z forward) to OpenGL eye space (x right, y up, -z forward).
  Eigen::Matrix4f world_to_cam = Eigen::Matrix4f::Identity();
  world_to_cam.topLeftCorner<3, 3>() =
      camera.rotation.normalized().toRotationMatrix().cast<float>();
  world_to_cam.topRightCorner<3, 1>() = camera.translation.cast<float>();
  const Eigen::Matrix4f flip = Eigen::Vector4f(1.f, -1.f, -1.f, 1.f).asDiagonal();
  v.view = flip * world_to_cam;
  v.eye = camera.center().cast<float>();
  // Fit the camera's image into the target while keeping its aspect (letterbox / pillarbox).
  const double cw = camera.width > 0 ? camera.width : width,
               ch = camera.height > 0 ? camera.height : height;
  const double s = std::min(v.width / cw, v.height / ch);
  const double fx = camera.fx * s, fy = camera.fy * s;
  const double cx = camera.cx * s + 0.5 * (v.width - cw * s);
  const double cy = camera.cy * s + 0.5 * (v.height - ch * s);
  Eigen::Matrix4f p = Eigen::Matrix4f::Zero();
  p(0, 0) = static_cast<float>(2.0 * fx / v.width);
  p(0, 2) = static_cast<float>(1.0 - 2.0 * cx / v.width);
  p(1, 1) = static_cast<float>(2.0 * fy / v.height);
  p(1, 2) = static_cast<float>(2.0 * cy / v.height - 1.0);
  p(2, 2) = (f + n) / (n - f);
  p(2, 3) = 2.f * f * n / (n - f);
  p(3, 2) = -1.f;
  v.projection = p;
  return v;
}

}  // namespace ss
