#pragma once
// What a strand fit is fitted to: per view the camera, orientation angles with their weights, a
// distance transform of the hair mask and a depth buffer of the occluding surfaces; the signed
// distance to the hair volume; and samples of the visible hair surface for the chamfer term.
// The hair surface is a scan or imported mesh when one is given, else the visual hull carved
// from the masks, with the head mesh taken out. Metres, y up; cameras as COLMAP defines them
// (world to camera, +z ahead, y down, principal point from the top-left pixel corner).
#include "core/fit/fit_view_index.hpp"
#include "core/fit/strand_param.hpp"
#include "core/geom/scalar_grid.hpp"
#include "core/scene/camera_rig.hpp"
#include "core/scene/mesh.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace ss::fit {

// The planes of one view as a fit reads them, all of the camera's size, row-major.
struct FitViewInput {
  Camera camera;                        // pinhole: the planes are those of Camera::project
  std::vector<float> angle;             // orientation, radians in [0, pi); NaN where none
  std::vector<float> variance;          // rad^2 (seed 000 eq. 1); empty = 1 everywhere
  std::vector<std::uint8_t> hair_mask;  // > 127 = hair
  std::vector<std::uint8_t> body_mask;  // optional (empty): > 127 = person; carves the hull
};

// One view ready for the terms.
struct FitView {
  Camera camera;
  int width = 0, height = 0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // world to camera
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  std::vector<float> angle;          // radians, NaN where there is no direction
  std::vector<float> weight;         // orientation weight: hair mask x normalised 1/Var^2, 0..1
  std::vector<float> mask_distance;  // pixels from the pixel centre to the nearest hair pixel
  // The same to the nearest pixel of the person (hair or body mask; the hair mask alone when
  // there is no body mask): what a point hidden behind the head must project into.
  std::vector<float> silhouette_distance;
  double mask_depth = 1.0;  // metres, camera distance to the scene centre: pixels -> metres
  int depth_step = 1;       // image pixels per depth-buffer pixel along each axis
  int depth_width = 0, depth_height = 0;
  std::vector<float> depth;  // camera z of the first hair or head surface; +inf where none
  // Tiles of the planes above (index_fit_view), so the image terms skip most pixel reads;
  // filled by build_fit_problem. The terms build one for themselves when it does not match the
  // view's size (a view made by hand); after changing the planes, rebuild it.
  FitViewIndex index;
  // Camera z of the surface seen at image position (x, y) (pixels), +inf outside the buffer.
  float depth_at(double x, double y) const {
    // Inline: the terms call this once per point and view.
    if (!(x >= 0 && y >= 0)) return std::numeric_limits<float>::infinity();
    const int i = static_cast<int>(x / depth_step), j = static_cast<int>(y / depth_step);
    if (i >= depth_width || j >= depth_height) return std::numeric_limits<float>::infinity();
    return depth[static_cast<std::size_t>(j) * depth_width + i];
  }
};

struct FitProblemOptions {
  float hull_cell = 0.005f;   // voxel size of the visual hull and the volume grid, metres
  float hull_margin = 0.12f;  // the hull box is the head's box grown by this, metres
  // 1/Var^2 is capped here and divided by it, so weights lie in [0, 1] (Var = 0.1 rad^2 or
  // less counts fully).
  double max_confidence = 100.0;
  int depth_size = 256;                 // the longer side of the depth buffers, pixels
  std::size_t surface_samples = 20000;  // at most this many chamfer targets
  // A surface sample counts as visible in a view when within this of the depth buffer, metres.
  double surface_visibility_tolerance = 0.004;
};

struct FitProblem {
  std::vector<FitView> views;
  Points surface_samples;  // chamfer targets on the visible hair surface
  // Signed distance to the hair volume (visual hull, or the closed hair mesh, minus the head),
  // metres, negative inside; points outside the grid take the value at its boundary.
  geom::ScalarGrid volume;
  std::shared_ptr<const MeshData> hair_surface;      // the mesh the samples and depth come from
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // of the head box
};

// Prepares the views, volume and samples. `head` is the head (closed mesh, occluder, not hair);
// `hair_mesh` an optional scan or imported mesh of the hair (replaces the visual hull as the
// surface; its inside replaces the hull when it is closed). Deterministic for any thread count.
// Throws std::invalid_argument naming the view (its camera name) for planes of the wrong size,
// non-finite or negative variance, a camera of non-positive size or focal length; for no views,
// an empty or open head mesh, or a hull without any hair.
FitProblem build_fit_problem(const std::vector<FitViewInput>& views, const MeshData& head,
                             const MeshData* hair_mesh = nullptr,
                             const FitProblemOptions& options = {});

// Projects a world point to pixel coordinates and camera z (z <= 0: behind the camera).
inline Eigen::Vector3d project_point(const FitView& view, const Eigen::Vector3d& p) {
  const Eigen::Vector3d c = view.rotation * p + view.translation;
  return {view.camera.fx * c.x() / c.z() + view.camera.cx,
          view.camera.fy * c.y() / c.z() + view.camera.cy, c.z()};
}

}  // namespace ss::fit
