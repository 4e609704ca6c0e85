#pragma once
// Picking on the CPU: which node lies under a pixel of the viewport.
#include "core/scene/scene.hpp"
#include "render/view_camera.hpp"

#include <optional>

namespace ss {

struct PickHit {
  NodeId node = 0;
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  // world
  float distance = 0.f;                                // along the ray, metres
};

// Nearest visible mesh hit by the ray through pixel (px, py), or the nearest strand point within
// `pixel_radius` of that pixel, whichever is closer to the eye.
std::optional<PickHit> pick(const Scene& scene, const ViewCamera& camera, float px, float py,
                            float pixel_radius = 5.f);

// Ray/triangle intersection (Moller-Trumbore); returns the ray parameter or nullopt.
std::optional<float> intersect_triangle(const Ray& ray, const Eigen::Vector3f& a,
                                        const Eigen::Vector3f& b, const Eigen::Vector3f& c);

}  // namespace ss
