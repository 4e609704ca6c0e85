#include "core/synthetic/demo_scene.hpp"

#include "core/geom/closest_point.hpp"

#include "core/synthetic/camera_ring.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace ss::synthetic {

namespace {

using Vec3 = Eigen::Vector3f;

// Hue in [0, 1) to a saturated display colour.
Vec3 hue_color(float h) {
  const float r = std::clamp(std::abs(h * 6 - 3) - 1, 0.0f, 1.0f);
  const float g = std::clamp(2 - std::abs(h * 6 - 2), 0.0f, 1.0f);
  const float b = std::clamp(2 - std::abs(h * 6 - 4), 0.0f, 1.0f);
  return (0.25f + 0.7f * Vec3(r, g, b).array()).matrix();
}

}  // namespace

GuideSetData pick_guides(const StrandSetData& hair, const MeshData& head, NodeId mesh_node,
                         std::size_t count) {
  const std::string problem = hair.validate();
  if (!problem.empty()) throw std::invalid_argument("pick_guides: invalid strand set: " + problem);
  const std::size_t S = hair.strand_count();
  if (S == 0) throw std::invalid_argument("pick_guides: strand set is empty");
  if (head.mesh.n_faces() == 0) throw std::invalid_argument("pick_guides: head mesh has no faces");
  for (std::size_t s = 0; s < S; ++s)
    if (hair.strand_size(s) == 0)
      throw std::invalid_argument("pick_guides: strand " + std::to_string(s) + " has no points");
  count = std::min(count, S);

  // Farthest-point sampling of the roots.
  std::vector<Vec3> roots(S);
  for (std::size_t s = 0; s < S; ++s) roots[s] = hair.root(s);
  std::size_t first = 0;
  for (std::size_t s = 1; s < S; ++s)
    if (roots[s].y() > roots[first].y()) first = s;
  std::vector<std::size_t> picked{first};
  std::vector<float> gap(S, std::numeric_limits<float>::infinity());
  while (picked.size() < count) {
    const Vec3 last = roots[picked.back()];
    std::size_t best = 0;
    float best_gap = -1;
    for (std::size_t s = 0; s < S; ++s) {
      gap[s] = std::min(gap[s], (roots[s] - last).squaredNorm());
      if (gap[s] > best_gap) {
        best_gap = gap[s];
        best = s;
      }
    }
    if (best_gap <= 0) break;  // only duplicate roots remain
    picked.push_back(best);
  }
  const std::size_t G = picked.size();

  GuideSetData guides;
  guides.mesh = mesh_node;
  StrandSetData& curves = guides.curves;
  std::uint32_t total = 0;
  curves.offsets.push_back(0);
  for (std::size_t s : picked) curves.offsets.push_back(total += hair.strand_size(s));
  curves.positions.resize(total, 3);
  const bool with_normals = hair.root_normals.rows() != 0;
  const bool with_colors = hair.colors.rows() != 0;
  const bool with_thickness = hair.thickness.size() != 0;
  if (with_normals) curves.root_normals.resize(static_cast<Eigen::Index>(G), 3);
  if (with_colors) curves.colors.resize(total, 3);
  if (with_thickness) curves.thickness.resize(total);
  for (std::size_t g = 0; g < G; ++g) {
    const std::size_t s = picked[g];
    const Eigen::Index n = hair.strand_size(s), from = hair.offsets[s], to = curves.offsets[g];
    curves.positions.middleRows(to, n) = hair.positions.middleRows(from, n);
    if (with_normals) curves.root_normals.row(g) = hair.root_normals.row(s);
    if (with_colors) curves.colors.middleRows(to, n) = hair.colors.middleRows(from, n);
    if (with_thickness) curves.thickness.segment(to, n) = hair.thickness.segment(from, n);
  }

  // Bind each root to its closest face; the box test skips most faces.
  const TriMesh& mesh = head.mesh;
  const std::size_t F = mesh.n_faces();
  std::vector<Vec3> corners(3 * F), box_lo(F), box_hi(F);
  for (const auto fh : mesh.faces()) {
    const std::size_t f = static_cast<std::size_t>(fh.idx());
    int a = 0;
    for (const auto vh : mesh.fv_range(fh)) {
      if (a == 3) break;
      const auto& q = mesh.point(vh);
      corners[3 * f + a++] = Vec3(q[0], q[1], q[2]);
    }
    box_lo[f] = corners[3 * f].cwiseMin(corners[3 * f + 1]).cwiseMin(corners[3 * f + 2]);
    box_hi[f] = corners[3 * f].cwiseMax(corners[3 * f + 1]).cwiseMax(corners[3 * f + 2]);
  }
  guides.root_faces.assign(G, -1);
  guides.root_barycentric.resize(static_cast<Eigen::Index>(G), 3);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, G), [&](const auto& range) {
    for (std::size_t g = range.begin(); g < range.end(); ++g) {
      const Vec3 p = roots[picked[g]];
      float best = std::numeric_limits<float>::infinity();
      int best_face = -1;
      Vec3 best_w(1, 0, 0);
      for (std::size_t f = 0; f < F; ++f) {
        const Vec3 out = (box_lo[f] - p).cwiseMax(p - box_hi[f]).cwiseMax(0.0f);
        if (out.squaredNorm() >= best) continue;
        const Vec3& a = corners[3 * f];
        const Vec3& b = corners[3 * f + 1];
        const Vec3& c = corners[3 * f + 2];
        const Vec3 w = geom::closest_point_barycentric(p, a, b, c);
        const float d = (w.x() * a + w.y() * b + w.z() * c - p).squaredNorm();
        if (d < best) {
          best = d;
          best_face = static_cast<int>(f);
          best_w = w;
        }
      }
      guides.root_faces[g] = best_face;
      guides.root_barycentric.row(static_cast<Eigen::Index>(g)) = best_w.transpose();
    }
  });

  guides.guide_colors.resize(static_cast<Eigen::Index>(G), 3);
  for (std::size_t g = 0; g < G; ++g) {
    const float h = std::fmod(0.618034f * static_cast<float>(g), 1.0f);
    guides.guide_colors.row(static_cast<Eigen::Index>(g)) = hue_color(h).transpose();
  }
  return guides;
}

DemoNodes build_demo_scene(Scene& scene, HairPreset preset, std::uint64_t seed) {
  HeadParams head_params;
  head_params.seed = seed;
  // OpenMesh meshes have no move constructor: build the mesh in place (guaranteed elision) rather
  // than copying it into the shared payload.
  std::shared_ptr<const MeshData> head(new MeshData(make_head_bust(head_params)));
  HairParams hair_params_ = hair_params(preset);
  hair_params_.seed = seed;
  hair_params_.head = head_params;
  auto hair = std::make_shared<const StrandSetData>(grow_hairstyle(*head, hair_params_));

  DemoNodes nodes;
  nodes.head = scene.add("Head", head);
  nodes.hair = scene.add("Hair", hair);
  nodes.guides = scene.add(
      "Guides", std::make_shared<const GuideSetData>(pick_guides(*hair, *head, nodes.head, 48)));
  nodes.cameras = scene.add("Cameras", std::make_shared<const CameraRigData>(make_camera_ring()));
  return nodes;
}

}  // namespace ss::synthetic
