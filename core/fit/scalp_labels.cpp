#include "core/fit/scalp_labels.hpp"

#include "core/geom/surface_query.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

namespace ss::fit {

namespace {

constexpr std::uint8_t kScalp = static_cast<std::uint8_t>(RegionLabel::Scalp);
constexpr std::uint8_t kFace = static_cast<std::uint8_t>(RegionLabel::Face);
constexpr std::uint8_t kBody = static_cast<std::uint8_t>(RegionLabel::Body);

bool in_head_part(std::uint8_t label) {
  return label == kScalp || label == kFace;
}

Eigen::Vector3f point_of(const TriMesh& mesh, int v) {
  const auto& p = mesh.point(TriMesh::VertexHandle(v));
  return {p[0], p[1], p[2]};
}

struct Votes {
  std::vector<std::uint16_t> seen, hair;
};

// For each head-part vertex, the views that see it and those of them that see hair there.
Votes count_votes(const MeshData& head, const std::vector<FitViewInput>& views,
                  const ScalpLabelOptions& options) {
  auto shared = std::make_shared<MeshData>(head);
  const geom::SurfaceQuery query({geom::SurfaceMesh{shared}});
  const TriMesh& mesh = head.mesh;
  const int n = static_cast<int>(mesh.n_vertices());
  Votes votes{std::vector<std::uint16_t>(n, 0), std::vector<std::uint16_t>(n, 0)};
  tbb::parallel_for(0, n, [&](int v) {
    if (!in_head_part(head.labels[v])) return;
    const Eigen::Vector3f p = point_of(mesh, v);
    const auto& nv = mesh.normal(TriMesh::VertexHandle(v));
    const Eigen::Vector3f normal(nv[0], nv[1], nv[2]);
    for (const FitViewInput& view : views) {
      const Camera& cam = view.camera;
      const Eigen::Vector3f centre = cam.center().cast<float>();
      const Eigen::Vector3f to_point = p - centre;
      const float distance = to_point.norm();
      if (!(distance > 0) || normal.dot(-to_point) <= 0) continue;
      const Eigen::Vector2d uv = cam.project(p.cast<double>());
      if (!(uv.x() >= 0 && uv.y() >= 0 && uv.x() < cam.width && uv.y() < cam.height)) continue;
      const std::size_t pix =
          static_cast<std::size_t>(uv.y()) * cam.width + static_cast<std::size_t>(uv.x());
      const bool hair = view.hair_mask[pix] > 127;
      const bool person = hair || view.body_mask.empty() || view.body_mask[pix] > 127;
      if (!person) continue;  // the head and the capture disagree here: no vote
      const geom::SurfaceHit hit = query.pick(centre, to_point / distance);
      if (hit.valid() && hit.distance < distance - options.visibility_tolerance) continue;
      ++votes.seen[v];
      votes.hair[v] += hair;
    }
  });
  return votes;
}

// The belief averaged over one-rings of head-part vertices, `iterations` times.
void smooth_belief(const MeshData& head, int iterations, std::vector<float>& belief) {
  const TriMesh& mesh = head.mesh;
  std::vector<float> next(belief.size());
  for (int it = 0; it < iterations; ++it) {
    for (const auto v : mesh.vertices()) {
      next[v.idx()] = belief[v.idx()];
      if (!in_head_part(head.labels[v.idx()])) continue;
      float sum = belief[v.idx()];
      int count = 1;
      for (const auto w : mesh.vv_range(v))
        if (in_head_part(head.labels[w.idx()])) sum += belief[w.idx()], ++count;
      next[v.idx()] = sum / static_cast<float>(count);
    }
    belief.swap(next);
  }
}

// Connected components of the vertices for which `member` holds; -1 elsewhere.
std::vector<int> components(const TriMesh& mesh, const std::vector<std::uint8_t>& member,
                            std::vector<std::size_t>* sizes) {
  std::vector<int> id(mesh.n_vertices(), -1);
  std::vector<int> stack;
  for (const auto seed : mesh.vertices()) {
    if (!member[seed.idx()] || id[seed.idx()] >= 0) continue;
    const int c = static_cast<int>(sizes->size());
    sizes->push_back(0);
    stack.assign(1, seed.idx());
    id[seed.idx()] = c;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      ++(*sizes)[c];
      for (const auto w : mesh.vv_range(TriMesh::VertexHandle(v)))
        if (member[w.idx()] && id[w.idx()] < 0) id[w.idx()] = c, stack.push_back(w.idx());
    }
  }
  return id;
}

std::size_t largest(const std::vector<std::size_t>& sizes) {
  return static_cast<std::size_t>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
}

// One scalp: the largest scalp component stays, other scalp islands become face, and face
// islands that touch no body vertex and are not the largest face region become scalp.
void clean_regions(MeshData& head) {
  const TriMesh& mesh = head.mesh;
  const std::size_t n = mesh.n_vertices();
  std::vector<std::uint8_t> scalp(n), face(n);
  for (std::size_t v = 0; v < n; ++v) scalp[v] = head.labels[v] == kScalp;
  std::vector<std::size_t> scalp_sizes;
  const std::vector<int> scalp_id = components(mesh, scalp, &scalp_sizes);
  if (scalp_sizes.empty()) return;
  const int keep = static_cast<int>(largest(scalp_sizes));
  for (std::size_t v = 0; v < n; ++v)
    if (scalp_id[v] >= 0 && scalp_id[v] != keep) head.labels[v] = kFace;
  for (std::size_t v = 0; v < n; ++v) face[v] = head.labels[v] == kFace;
  std::vector<std::size_t> face_sizes;
  const std::vector<int> face_id = components(mesh, face, &face_sizes);
  if (face_sizes.empty()) return;
  std::vector<std::uint8_t> touches_body(face_sizes.size(), 0);
  for (const auto v : mesh.vertices())
    if (face_id[v.idx()] >= 0)
      for (const auto w : mesh.vv_range(v))
        if (head.labels[w.idx()] == kBody) touches_body[face_id[v.idx()]] = 1;
  const int main_face = static_cast<int>(largest(face_sizes));
  for (std::size_t v = 0; v < n; ++v)
    if (face_id[v] >= 0 && face_id[v] != main_face && !touches_body[face_id[v]])
      head.labels[v] = kScalp;
}

void check_inputs(const MeshData& head, const std::vector<FitViewInput>& views) {
  if (!head.has_labels())
    throw std::invalid_argument("label_scalp_from_views: the head mesh has no labels");
  if (std::none_of(head.labels.begin(), head.labels.end(), in_head_part))
    throw std::invalid_argument("label_scalp_from_views: no vertex is labelled scalp or face");
  for (const FitViewInput& v : views) {
    const std::size_t pixels = static_cast<std::size_t>(v.camera.width) * v.camera.height;
    if (v.hair_mask.size() != pixels || (!v.body_mask.empty() && v.body_mask.size() != pixels))
      throw std::invalid_argument("label_scalp_from_views: a mask of camera '" + v.camera.name +
                                  "' does not have the camera's size");
  }
}

}  // namespace

ScalpLabelStats label_scalp_from_views(MeshData& head, const std::vector<FitViewInput>& views,
                                       const ScalpLabelOptions& options) {
  check_inputs(head, views);
  const Votes votes = count_votes(head, views, options);
  const std::size_t n = head.mesh.n_vertices();
  ScalpLabelStats stats;
  std::vector<float> belief(n, 0.0f);
  for (std::size_t v = 0; v < n; ++v) {
    if (!in_head_part(head.labels[v])) continue;
    ++stats.head_vertices;
    const float prior = head.labels[v] == kScalp ? 1.0f : 0.0f;
    belief[v] = prior;
    if (votes.seen[v] < options.min_views) continue;
    ++stats.seen;
    const float vote = static_cast<float>(votes.hair[v]) / static_cast<float>(votes.seen[v]);
    belief[v] = options.prior_weight * prior + (1 - options.prior_weight) * vote;
  }
  smooth_belief(head, options.smoothing_iterations, belief);
  for (std::size_t v = 0; v < n; ++v)
    if (in_head_part(head.labels[v])) head.labels[v] = belief[v] > 0.5f ? kScalp : kFace;
  clean_regions(head);
  stats.scalp = head.count_label(RegionLabel::Scalp);
  return stats;
}

}  // namespace ss::fit
