#include "core/metrics/head_metrics.hpp"

#include "core/geom/point_kd_tree.hpp"
#include "core/geom/surface_query.hpp"

#include <algorithm>
#include <memory>
#include <stdexcept>

namespace ss {

namespace {

Eigen::Vector3f point_of(const TriMesh& m, TriMesh::VertexHandle v) {
  const auto& p = m.point(v);
  return {p[0], p[1], p[2]};
}

bool head_part(std::uint8_t label) {
  return label == static_cast<std::uint8_t>(RegionLabel::Scalp) ||
         label == static_cast<std::uint8_t>(RegionLabel::Face);
}

}  // namespace

HeadAgreement compare_heads(const MeshData& reference, const MeshData& found) {
  if (reference.mesh.n_faces() == 0 || found.mesh.n_faces() == 0)
    throw std::invalid_argument("compare_heads: a mesh without faces");
  if (!reference.has_labels() || !found.has_labels())
    throw std::invalid_argument("compare_heads: a mesh without labels");
  const geom::SurfaceQuery query({geom::SurfaceMesh{std::make_shared<MeshData>(found)}});
  std::vector<Eigen::Vector3f> points;
  for (const auto v : found.mesh.vertices()) points.push_back(point_of(found.mesh, v));
  geom::PointVectorAdaptor adaptor{&points};
  geom::PointKdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  const auto scalp = static_cast<std::uint8_t>(RegionLabel::Scalp);
  std::vector<double> distances;
  std::size_t both = 0, either = 0;
  for (const auto v : reference.mesh.vertices()) {
    const Eigen::Vector3f p = point_of(reference.mesh, v);
    const std::uint8_t label = reference.labels[v.idx()];
    if (head_part(label)) distances.push_back(query.closest_point(p).distance);
    std::uint32_t index = 0;
    float d2 = 0;
    nanoflann::KNNResultSet<float, std::uint32_t> result(1);
    result.init(&index, &d2);
    tree.findNeighbors(result, p.data(), nanoflann::SearchParams());
    const bool a = label == scalp, b = found.labels[index] == scalp;
    both += a && b;
    either += a || b;
  }
  HeadAgreement h;
  if (!distances.empty()) {
    double sum = 0;
    for (double d : distances) sum += d;
    h.mean_distance = sum / static_cast<double>(distances.size());
    const auto p95 = distances.begin() + static_cast<std::ptrdiff_t>(0.95 * (distances.size() - 1));
    std::nth_element(distances.begin(), p95, distances.end());
    h.p95_distance = *p95;
  }
  h.scalp_iou = either ? static_cast<double>(both) / static_cast<double>(either) : 1.0;
  return h;
}

}  // namespace ss
