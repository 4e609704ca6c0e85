#include "core/groom/guide_binding.hpp"

#include "core/groom/guide_edit.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <stdexcept>

namespace ss::groom {

namespace {

// The closest hit of every root within the tolerance (invalid hits for the others).
std::vector<geom::SurfaceHit> closest_hits(const geom::SurfaceQuery& query,
                                           const StrandSetData& curves, float tolerance) {
  std::vector<geom::SurfaceHit> hits(curves.strand_count());
  tbb::parallel_for(std::size_t{0}, hits.size(), [&](std::size_t g) {
    if (curves.strand_size(g) > 0) hits[g] = query.closest_point(curves.root(g), tolerance);
  });
  return hits;
}

int most_voted_mesh(const std::vector<geom::SurfaceHit>& hits, std::size_t meshes) {
  std::vector<std::size_t> votes(meshes, 0);
  for (const geom::SurfaceHit& h : hits)
    if (h.valid()) ++votes[static_cast<std::size_t>(h.mesh)];
  const auto best = std::max_element(votes.begin(), votes.end());
  return *best == 0 ? -1 : static_cast<int>(best - votes.begin());
}

}  // namespace

GuideBinding bind_guides(const StrandSetData& curves, const std::vector<geom::SurfaceMesh>& meshes,
                         float tolerance) {
  if (meshes.empty()) throw std::invalid_argument("bind_guides: no mesh to bind the guides to");
  if (!(tolerance >= 0)) throw std::invalid_argument("bind_guides: negative tolerance");
  GuideBinding out;
  const std::size_t n = curves.strand_count();
  out.guides.curves = curves;
  out.guides.root_faces.assign(n, -1);
  out.guides.root_barycentric = PointMatrix::Zero(static_cast<Eigen::Index>(n), 3);
  out.guides.guide_colors.resize(static_cast<Eigen::Index>(n), 3);
  for (std::size_t g = 0; g < n; ++g)
    out.guides.guide_colors.row(static_cast<Eigen::Index>(g)) = guide_color(g).transpose();
  const geom::SurfaceQuery all(meshes);
  std::vector<geom::SurfaceHit> hits = closest_hits(all, curves, tolerance);
  out.mesh = most_voted_mesh(hits, meshes.size());
  out.unbound = n;
  if (out.mesh < 0) return out;
  out.guides.mesh = meshes[static_cast<std::size_t>(out.mesh)].tag;
  // Roots nearer another candidate may still lie within the tolerance of the chosen one.
  if (meshes.size() > 1)
    hits = closest_hits(geom::SurfaceQuery({meshes[static_cast<std::size_t>(out.mesh)]}), curves,
                        tolerance);
  out.unbound = 0;
  for (std::size_t g = 0; g < n; ++g) {
    if (!hits[g].valid()) {
      ++out.unbound;
      continue;
    }
    out.guides.root_faces[g] = hits[g].face;
    out.guides.root_barycentric.row(static_cast<Eigen::Index>(g)) = hits[g].barycentric.transpose();
  }
  return out;
}

}  // namespace ss::groom
