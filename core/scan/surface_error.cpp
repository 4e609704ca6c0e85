#include "core/scan/surface_error.hpp"

#include "core/geom/surface_query.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace ss::scan {

namespace {

struct Sample {
  float distance = 0;
  float area = 0;
};

SurfaceErrorStats stats(std::vector<Sample> samples) {
  SurfaceErrorStats s;
  double weighted = 0;
  for (const Sample& x : samples) {
    s.area_m2 += x.area;
    weighted += static_cast<double>(x.area) * x.distance;
  }
  if (!(s.area_m2 > 0)) return {};
  s.mean_m = weighted / s.area_m2;
  std::sort(samples.begin(), samples.end(),
            [](const Sample& a, const Sample& b) { return a.distance < b.distance; });
  const double target = 0.95 * s.area_m2;
  double cumulative = 0;
  s.p95_m = samples.back().distance;
  for (const Sample& x : samples) {
    cumulative += x.area;
    if (cumulative >= target) {
      s.p95_m = x.distance;
      break;
    }
  }
  return s;
}

}  // namespace

SurfaceError surface_error(const MeshData& result, const Eigen::Isometry3d& result_to_truth,
                           const MeshData& truth, bool require_hair_labels) {
  if (result.mesh.n_vertices() == 0 || result.mesh.n_faces() == 0)
    throw std::invalid_argument("surface_error: the result mesh is empty");
  if (truth.mesh.n_vertices() == 0 || truth.mesh.n_faces() == 0)
    throw std::invalid_argument("surface_error: the true mesh is empty");
  if (require_hair_labels && !truth.has_labels())
    throw std::invalid_argument("surface_error: the true mesh has no labels");

  const std::size_t n = result.mesh.n_vertices();
  std::vector<float> area(n, 0.f);
  for (const auto fh : result.mesh.faces()) {
    auto fv = result.mesh.cfv_iter(fh);
    const auto a = *fv, b = *++fv, c = *++fv;
    const auto& pa = result.mesh.point(a);
    const auto& pb = result.mesh.point(b);
    const auto& pc = result.mesh.point(c);
    const float third = 0.5f * ((pb - pa) % (pc - pa)).norm() / 3.f;
    area[static_cast<std::size_t>(a.idx())] += third;
    area[static_cast<std::size_t>(b.idx())] += third;
    area[static_cast<std::size_t>(c.idx())] += third;
  }

  geom::SurfaceMesh entry;
  entry.mesh = std::shared_ptr<const MeshData>(&truth, [](const MeshData*) {});
  geom::SurfaceQuery query({entry});
  const Eigen::Matrix3d R = result_to_truth.linear();
  const Eigen::Vector3d t = result_to_truth.translation();
  std::vector<float> distance(n, 0.f);
  std::vector<std::uint8_t> hair(n, 0);
  const bool labels = truth.has_labels();
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    const auto& p = result.mesh.point(OpenMesh::VertexHandle(static_cast<int>(i)));
    const Eigen::Vector3d q = R * Eigen::Vector3d(p[0], p[1], p[2]) + t;
    const geom::SurfaceHit hit = query.closest_point(q.cast<float>());
    if (!hit.valid()) return;
    distance[i] = hit.distance;
    if (!labels) return;
    // The label of the face's corner with the largest barycentric weight.
    auto fv = truth.mesh.cfv_iter(OpenMesh::FaceHandle(hit.face));
    int corner[3];
    for (int k = 0; k < 3; ++k, ++fv) corner[k] = fv->idx();
    int best = 0;
    for (int k = 1; k < 3; ++k)
      if (hit.barycentric[k] > hit.barycentric[best]) best = k;
    hair[i] = truth.labels[static_cast<std::size_t>(corner[best])] ==
              static_cast<std::uint8_t>(RegionLabel::Hair);
  });

  std::vector<Sample> all, on_hair;
  all.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(area[i] > 0)) continue;
    all.push_back({distance[i], area[i]});
    if (hair[i]) on_hair.push_back({distance[i], area[i]});
  }
  SurfaceError e;
  e.all = stats(std::move(all));
  e.hair = stats(std::move(on_hair));
  return e;
}

}  // namespace ss::scan
