#include "core/scan/depth_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ss::scan {

namespace {

std::size_t pixel_count(const TofIntrinsics& k) {
  return std::size_t(k.width) * k.height;
}

void check_size(std::size_t got, std::size_t want, const char* what) {
  if (got != want)
    throw std::invalid_argument(std::string("depth mesh: ") + what + " has " + std::to_string(got) +
                                " entries, the image has " + std::to_string(want) + " pixels");
}

}  // namespace

void check_intrinsics(const TofIntrinsics& k, const std::string& what) {
  if (k.width <= 0 || k.height <= 0 || k.width > 1 << 15 || k.height > 1 << 15)
    throw std::invalid_argument(what + ": image size " + std::to_string(k.width) + "x" +
                                std::to_string(k.height) + " is not usable");
  if (!(k.fx > 0) || !(k.fy > 0) || !std::isfinite(k.fx) || !std::isfinite(k.fy) ||
      !std::isfinite(k.cx) || !std::isfinite(k.cy))
    throw std::invalid_argument(what + ": focal lengths must be positive and finite (fx " +
                                std::to_string(k.fx) + ", fy " + std::to_string(k.fy) + ")");
}

Eigen::Vector3f back_project(const TofIntrinsics& k, int u, int v, float depth) {
  return Eigen::Vector3f(float((u + 0.5 - k.cx) / k.fx) * depth,
                         float((v + 0.5 - k.cy) / k.fy) * depth, depth);
}

std::vector<std::uint8_t> foreground_mask(const TofIntrinsics& intrinsics, const TofFrame& frame,
                                          const DepthMeshOptions& options) {
  check_intrinsics(intrinsics, "depth mesh");
  const std::size_t n = pixel_count(intrinsics);
  check_size(frame.depth_m.size(), n, "depth image");
  check_size(frame.amplitude.size(), n, "amplitude image");
  std::vector<std::uint8_t> mask(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float z = frame.depth_m[i], a = frame.amplitude[i];
    // Written so that NaN fails every comparison and ends up background.
    mask[i] = z >= options.min_depth && z <= options.max_depth && a >= options.min_amplitude &&
              std::isfinite(z);
  }
  return mask;
}

ViewMesh triangulate_depth(const TofIntrinsics& intrinsics, const std::vector<float>& depth,
                           const std::vector<float>& amplitude, const std::vector<float>& variance,
                           const DepthMeshOptions& options) {
  check_intrinsics(intrinsics, "depth mesh");
  if (!(options.max_view_angle > 0 && options.max_view_angle < float(M_PI / 2)))
    throw std::invalid_argument("depth mesh: max_view_angle must lie in (0, pi/2), got " +
                                std::to_string(options.max_view_angle));
  const int w = intrinsics.width, h = intrinsics.height;
  const std::size_t n = pixel_count(intrinsics);
  check_size(depth.size(), n, "depth image");
  if (!amplitude.empty()) check_size(amplitude.size(), n, "amplitude image");
  if (!variance.empty()) check_size(variance.size(), n, "variance image");

  std::vector<Eigen::Vector3f> p(n);
  std::vector<std::uint8_t> valid(n, 0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const std::size_t i = std::size_t(v) * w + u;
      const float z = depth[i];
      if (z > 0 && std::isfinite(z)) {
        valid[i] = 1;
        p[i] = back_project(intrinsics, u, v, z);
      }
    }

  const float cos_max = std::cos(options.max_view_angle);
  const float edge_ratio_sq = options.max_edge_over_depth * options.max_edge_over_depth;
  std::vector<std::array<int, 3>> faces;  // pixel indices
  auto try_face = [&](int a, int b, int c) {
    const Eigen::Vector3f& pa = p[a];
    const Eigen::Vector3f& pb = p[b];
    const Eigen::Vector3f& pc = p[c];
    const float mean_z = (pa.z() + pb.z() + pc.z()) / 3.0f;
    const float longest =
        std::max({(pb - pa).squaredNorm(), (pc - pb).squaredNorm(), (pa - pc).squaredNorm()});
    if (longest > edge_ratio_sq * mean_z * mean_z) return;
    const Eigen::Vector3f normal = (pb - pa).cross(pc - pa);
    const Eigen::Vector3f to_camera = -(pa + pb + pc) / 3.0f;
    const float nn = normal.norm(), cn = to_camera.norm();
    if (!(nn > 0) || !(cn > 0)) return;
    // Also rejects faces turned away from the camera (cosine below 0).
    if (normal.dot(to_camera) < cos_max * nn * cn) return;
    faces.push_back({a, b, c});
  };
  for (int v = 0; v + 1 < h; ++v)
    for (int u = 0; u + 1 < w; ++u) {
      const int a = v * w + u, b = a + 1, c = a + w, d = c + 1;
      if (!(valid[a] && valid[b] && valid[c] && valid[d])) continue;
      // With x right and y down, (a, c, b) is counter-clockwise seen from the camera.
      if ((p[a] - p[d]).squaredNorm() <= (p[b] - p[c]).squaredNorm()) {
        try_face(a, c, d);
        try_face(a, d, b);
      } else {
        try_face(a, c, b);
        try_face(b, c, d);
      }
    }

  std::vector<int> vertex_of(n, -1);
  ViewMesh mesh;
  mesh.width = w;
  mesh.height = h;
  for (const auto& f : faces)
    for (int c : f)
      if (vertex_of[c] < 0) vertex_of[c] = 0;
  // Numbered in pixel order, so a vertex's index grows with v * width + u.
  for (std::size_t i = 0; i < n; ++i)
    if (vertex_of[i] == 0) {
      vertex_of[i] = int(mesh.points.size());
      mesh.points.push_back(p[i]);
      mesh.pixel.push_back(int(i));
      mesh.amplitude.push_back(amplitude.empty() ? 0.0f : amplitude[i]);
      mesh.depth_variance.push_back(variance.empty() ? 0.0f : variance[i]);
    }
  mesh.hair.assign(mesh.points.size(), 0);
  mesh.normals.assign(mesh.points.size(), Eigen::Vector3f::Zero());
  mesh.triangles.reserve(faces.size());
  for (const auto& f : faces) {
    const std::array<int, 3> t = {vertex_of[f[0]], vertex_of[f[1]], vertex_of[f[2]]};
    mesh.triangles.push_back(t);
    // The cross product's length is twice the area: area weighting for free.
    const Eigen::Vector3f fn =
        (mesh.points[t[1]] - mesh.points[t[0]]).cross(mesh.points[t[2]] - mesh.points[t[0]]);
    for (int c : t) mesh.normals[c] += fn;
  }
  for (std::size_t i = 0; i < mesh.points.size(); ++i) {
    Eigen::Vector3f& nrm = mesh.normals[i];
    const float len = nrm.norm();
    // Every kept vertex has a front-facing face, so len > 0 except for degenerate float input.
    nrm = len > 0 ? Eigen::Vector3f(nrm / len) : Eigen::Vector3f(-mesh.points[i].normalized());
    if (nrm.dot(mesh.points[i]) > 0) nrm = -nrm;
  }
  return mesh;
}

ViewMesh depth_mesh(const TofIntrinsics& intrinsics, const TofFrame& frame,
                    const DepthMeshOptions& options) {
  const std::vector<std::uint8_t> mask = foreground_mask(intrinsics, frame, options);
  std::vector<float> depth(mask.size(), 0.0f);
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) depth[i] = frame.depth_m[i];
  return triangulate_depth(intrinsics, depth, frame.amplitude, {}, options);
}

}  // namespace ss::scan
