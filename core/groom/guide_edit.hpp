#pragma once
// Guide-curve edits of the Groom workspace as plain functions: each takes a guide set (or one
// curve) and returns the edited copy, so the panel pushes the result through the undo stack and
// tests check the geometry. Curves are root first, metres, world space.
#include "core/geom/surface_query.hpp"
#include "core/scene/guide_set.hpp"
#include "core/scene/mesh.hpp"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <vector>

namespace ss::groom {

using Polyline = std::vector<Eigen::Vector3f>;

// Where a guide is rooted: a point of a face of the bound mesh.
struct GuideRoot {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Vector3f normal = Eigen::Vector3f::UnitY();
  int face = -1;
  Eigen::Vector3f barycentric = Eigen::Vector3f::Zero();
};

// The faces of a mesh whose three corners carry a label (the scalp), as a surface of its own
// that roots snap to. Mesh coordinates.
class RegionSurface {
 public:
  RegionSurface(std::shared_ptr<const MeshData> mesh, RegionLabel label = RegionLabel::Scalp);
  bool empty() const { return faces_.empty(); }
  const std::shared_ptr<const MeshData>& mesh() const { return mesh_; }
  RegionLabel label() const { return label_; }
  // The closest point of the region to p, its face in the whole mesh, barycentrics there and
  // the interpolated unit vertex normal; nullopt for an empty region.
  std::optional<GuideRoot> snap(const Eigen::Vector3f& p) const;

 private:
  std::shared_ptr<const MeshData> mesh_;
  RegionLabel label_;
  std::vector<int> faces_;  // region face -> mesh face
  geom::SurfaceQuery query_;
};

// `points` points evenly spaced in arc length along the curve (first and last kept). Curves of
// one point or zero length come back as `points` copies of their first point.
Polyline resample_polyline(const Polyline& curve, int points);

// The guide an artist's stroke draws: the stroke's surface points lifted `offset` metres along
// their normals, rooted at `root` (the stroke's start snapped to the scalp), resampled to
// `points` points. Strokes shorter than 1 mm give an empty curve.
Polyline guide_from_stroke(const std::vector<geom::SurfaceHit>& stroke, float offset,
                           const GuideRoot& root, int points);

// Laplacian smoothing with the root fixed: each pass moves every other point `strength` (0..1)
// of the way to the mean of its neighbours and the tip half that far towards the straight
// continuation of the two segments before it. Like a smooth brush, it shortens wiggly curves.
Polyline smooth_polyline(const Polyline& curve, int passes, float strength);

// The root part of the curve up to `fraction` (0..1] of its length, resampled to the same count.
Polyline cut_polyline(const Polyline& curve, float fraction);

// The curve continued `length` metres along its tip direction, resampled to the same count.
Polyline extend_polyline(const Polyline& curve, float length);

// Moves point `index` to `target`; the other points move with it by a weight falling smoothly
// from 1 at `index` to 0 at `radius` points away (the root never moves unless index is 0).
Polyline drag_point(const Polyline& curve, int index, const Eigen::Vector3f& target, float radius);

// Pushes every point after the root to at least `offset` metres outside the closed meshes of
// `surface` (along the closest point's normal), so edits never sink a guide into the head.
void keep_above_surface(Polyline& curve, const geom::SurfaceQuery& surface, float offset);

// --- Guide-set edits; colours, root faces and barycentrics stay in step with the curves. ---

// Adds a guide rooted at `root` (on mesh `guides.mesh`), with display colour `color`.
GuideSetData with_guide_added(const GuideSetData& guides, const Polyline& curve,
                              const GuideRoot& root, const Eigen::Vector3f& color);
// Replaces the curve of guide `index` (its root binding is kept unless `root` is given).
GuideSetData with_guide_replaced(const GuideSetData& guides, std::size_t index,
                                 const Polyline& curve,
                                 const std::optional<GuideRoot>& root = std::nullopt);
// Removes the listed guides (indices in any order, duplicates ignored).
GuideSetData with_guides_removed(const GuideSetData& guides, std::vector<std::size_t> which);
GuideSetData with_guide_color(const GuideSetData& guides, std::size_t index,
                              const Eigen::Vector3f& color);
// Mirrored copies of the listed guides across the sagittal plane x = `plane_x` (the head's
// left-right symmetry plane in the demo and scan conventions), roots snapped to `scalp`. Guides
// that would land on themselves (root within 2 mm of the plane) are skipped.
GuideSetData with_guides_mirrored(const GuideSetData& guides, const std::vector<std::size_t>& which,
                                  const RegionSurface& scalp, float plane_x = 0.f);

// The curve of guide `index` as a polyline.
Polyline guide_curve(const GuideSetData& guides, std::size_t index);
// A distinct display hue for guide number `index` (golden-angle steps around the wheel).
Eigen::Vector3f guide_color(std::size_t index);

}  // namespace ss::groom
