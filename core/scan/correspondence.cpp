#include "core/scan/correspondence.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include "core/geom/point_kd_tree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace ss::scan {

namespace {

using PointCloud = geom::PointVectorAdaptor;
using Tree = geom::PointKdTree;

// A one-nearest result set (nanoflann's KNNResultSet would need arrays for k = 1). Among points the
// walk offers at equal distance the lower index wins; the build and the walk are deterministic.
class Nearest {
 public:
  using DistanceType = float;
  using IndexType = std::uint32_t;

  explicit Nearest(float radius_squared) : best_(radius_squared) {}

  bool full() const { return true; }
  float worstDist() const { return best_; }
  bool addPoint(float distance, std::uint32_t index) {
    if (distance < best_ || (distance == best_ && found_ && index < index_)) {
      best_ = distance;
      index_ = index;
      found_ = true;
    }
    return true;
  }
  bool found() const { return found_; }
  std::uint32_t index() const { return index_; }
  float distance() const { return best_; }

 private:
  float best_;
  std::uint32_t index_ = 0;
  bool found_ = false;
};

void check_mesh(const ViewMesh& mesh, const char* role) {
  const std::size_t n = mesh.points.size();
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument(std::string("correspondence: ") + role + " mesh: " + what);
  };
  if (mesh.normals.size() != n)
    fail("has " + std::to_string(mesh.normals.size()) + " normals for " + std::to_string(n) +
         " points");
  if (!mesh.hair.empty() && mesh.hair.size() != n)
    fail("has " + std::to_string(mesh.hair.size()) + " hair labels for " + std::to_string(n) +
         " points");
  if (n > std::numeric_limits<std::uint32_t>::max()) fail("too many points");
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int c : mesh.triangles[t])
      if (c < 0 || std::size_t(c) >= n)
        fail("triangle " + std::to_string(t) + " refers to vertex " + std::to_string(c) + " of " +
             std::to_string(n));
}

}  // namespace

struct MeshPointIndex::Impl {
  const ViewMesh* mesh = nullptr;
  Eigen::Isometry3d to_common;
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<std::uint8_t> boundary;
  PointCloud cloud;
  std::unique_ptr<Tree> tree;
};

MeshPointIndex::MeshPointIndex(const ViewMesh& mesh, const Eigen::Isometry3d& to_common)
    : impl_(std::make_unique<Impl>()) {
  check_mesh(mesh, "target");
  Impl& m = *impl_;
  m.mesh = &mesh;
  m.to_common = to_common;
  const Eigen::Matrix3f r = to_common.linear().cast<float>();
  const Eigen::Vector3f t = to_common.translation().cast<float>();
  const std::size_t n = mesh.points.size();
  m.points.resize(n);
  m.normals.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    m.points[i] = r * mesh.points[i] + t;
    m.normals[i] = r * mesh.normals[i];
  }

  // An edge used by exactly one triangle is on the border. Keys are (min, max) vertex pairs.
  m.boundary.assign(n, 0);
  std::vector<std::pair<std::uint64_t, int>> edges;
  edges.reserve(mesh.triangles.size() * 3);
  for (const auto& tri : mesh.triangles)
    for (int e = 0; e < 3; ++e) {
      const auto a = std::uint32_t(tri[e]), b = std::uint32_t(tri[(e + 1) % 3]);
      const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      edges.emplace_back(key, 0);
    }
  std::sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].first == edges[i].first) ++j;
    if (j - i == 1) {
      m.boundary[edges[i].first >> 32] = 1;
      m.boundary[edges[i].first & 0xffffffffu] = 1;
    }
    i = j;
  }

  m.cloud.points = &m.points;
  if (n > 0) {
    m.tree = std::make_unique<Tree>(3, m.cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  }
}

MeshPointIndex::~MeshPointIndex() = default;

const ViewMesh& MeshPointIndex::mesh() const {
  return *impl_->mesh;
}
const Eigen::Isometry3d& MeshPointIndex::to_common() const {
  return impl_->to_common;
}
const std::vector<Eigen::Vector3f>& MeshPointIndex::points() const {
  return impl_->points;
}
const std::vector<Eigen::Vector3f>& MeshPointIndex::normals() const {
  return impl_->normals;
}
const std::vector<std::uint8_t>& MeshPointIndex::boundary() const {
  return impl_->boundary;
}

int MeshPointIndex::nearest(const Eigen::Vector3f& p, float* squared_distance) const {
  if (!impl_->tree || !p.allFinite()) {
    if (squared_distance) *squared_distance = std::numeric_limits<float>::infinity();
    return -1;
  }
  Nearest result(std::numeric_limits<float>::max());
  impl_->tree->findNeighbors(result, p.data(), nanoflann::SearchParams());
  if (!result.found()) {
    if (squared_distance) *squared_distance = std::numeric_limits<float>::infinity();
    return -1;
  }
  if (squared_distance) *squared_distance = result.distance();
  return int(result.index());
}

std::vector<Correspondence> find_correspondences(const ViewMesh& source,
                                                 const Eigen::Isometry3d& source_to_common,
                                                 const MeshPointIndex& target,
                                                 const CorrespondenceOptions& options) {
  check_mesh(source, "source");
  if (!(options.max_distance > 0) || !std::isfinite(options.max_distance))
    throw std::invalid_argument("correspondence: max_distance must be positive and finite, got " +
                                std::to_string(options.max_distance));
  const std::size_t n = source.points.size();
  const ViewMesh& target_mesh = target.mesh();
  const auto& target_points = target.points();
  if (n == 0 || target_points.empty()) return {};

  const bool skip_source_hair = options.skip_hair_source && !source.hair.empty();
  const bool skip_target_hair = options.skip_hair_target && !target_mesh.hair.empty();
  const Eigen::Matrix3f r = source_to_common.linear().cast<float>();
  const Eigen::Vector3f t = source_to_common.translation().cast<float>();
  const float radius_squared = options.max_distance * options.max_distance;
  // Angles of pi or more accept every pair, so the cosine test is only applied below pi.
  const bool test_normals = options.max_normal_angle < float(M_PI);
  const float min_cos = std::cos(std::max(0.0f, options.max_normal_angle));
  const auto& boundary = target.boundary();
  const auto& target_normals = target.normals();

  // Each source vertex writes its own slot, so the result does not depend on how TBB splits.
  // A pair whose nearest target is hair (or border) is dropped rather than re-searched among the
  // remaining vertices: the second-nearest would lie beside the region, a worse partner than none.
  std::vector<int> match(n, -1);
  std::vector<float> dist(n, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 512),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        if (skip_source_hair && source.hair[i]) continue;
                        const Eigen::Vector3f p = r * source.points[i] + t;
                        float d2 = 0;
                        const int j = target.nearest(p, &d2);
                        if (j < 0 || !(d2 <= radius_squared)) continue;
                        if (skip_target_hair && target_mesh.hair[j]) continue;
                        if (options.reject_boundary && boundary[j]) continue;
                        if (test_normals) {
                          const Eigen::Vector3f ns = r * source.normals[i];
                          if (ns.dot(target_normals[j]) < min_cos) continue;
                        }
                        match[i] = j;
                        dist[i] = std::sqrt(d2);
                      }
                    });

  std::vector<Correspondence> out;
  for (std::size_t i = 0; i < n; ++i)
    if (match[i] >= 0) out.push_back({int(i), match[i], dist[i]});
  return out;
}

}  // namespace ss::scan
