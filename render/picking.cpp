#include "render/picking.hpp"

#include <cmath>

namespace ss {

std::optional<float> intersect_triangle(const Ray& ray, const Eigen::Vector3f& a,
                                        const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  const Eigen::Vector3f e1 = b - a, e2 = c - a;
  const Eigen::Vector3f p = ray.direction.cross(e2);
  const float det = e1.dot(p);
  if (std::abs(det) < 1e-12f) return std::nullopt;
  const float inv = 1.f / det;
  const Eigen::Vector3f s = ray.origin - a;
  const float u = s.dot(p) * inv;
  if (u < 0.f || u > 1.f) return std::nullopt;
  const Eigen::Vector3f q = s.cross(e1);
  const float v = ray.direction.dot(q) * inv;
  if (v < 0.f || u + v > 1.f) return std::nullopt;
  const float t = e2.dot(q) * inv;
  if (t <= 0.f) return std::nullopt;
  return t;
}

std::optional<PickHit> pick(const Scene& scene, const ViewCamera& camera, float px, float py,
                            float pixel_radius) {
  const Ray ray = camera.pick_ray(px, py);
  std::optional<PickHit> best;
  auto offer = [&](NodeId id, const Eigen::Vector3f& p) {
    const float d = (p - ray.origin).dot(ray.direction);
    if (d > 0.f && (!best || d < best->distance)) best = PickHit{id, p, d};
  };
  for (NodeId id : scene.order()) {
    const Node& node = *scene.find(id);
    if (!node.visible) continue;
    const Eigen::Matrix4f m = scene.world_matrix(id);
    if (auto mesh = node.as<MeshData>()) {
      const TriMesh& tm = mesh->mesh;
      for (const auto fh : tm.faces()) {
        Eigen::Vector3f v[3];
        int k = 0;
        for (const auto vh : tm.fv_range(fh)) {
          const auto& p = tm.point(vh);
          v[k++] = (m * Eigen::Vector4f(p[0], p[1], p[2], 1.f)).head<3>();
        }
        if (auto t = intersect_triangle(ray, v[0], v[1], v[2]))
          offer(id, ray.origin + *t * ray.direction);
      }
    } else if (auto set = node.as<StrandSetData>()) {
      for (Eigen::Index i = 0; i < set->positions.rows(); ++i) {
        const Eigen::Vector3f w = (m * set->positions.row(i).transpose().homogeneous()).head<3>();
        const Eigen::Vector3f s = camera.project(w);
        if (s.z() < -1.f || s.z() > 1.f) continue;
        if (std::hypot(s.x() - px, s.y() - py) <= pixel_radius) offer(id, w);
      }
    }
  }
  return best;
}

}  // namespace ss
