#pragma once
// The visual hull of a multi-view capture: the solid whose every point projects inside the
// silhouette of every view that sees it, carved on a regular grid over the region the cameras
// look at. Metres, y up; cameras as COLMAP defines them (pinhole, world to camera).
#include "core/geom/scalar_grid.hpp"
#include "core/scene/camera_rig.hpp"
#include "core/scene/mesh.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace ss {

// One view's silhouette: a pinhole camera and a mask of the camera's size (row-major, top row
// first, > 127 = inside).
struct SilhouetteView {
  Camera camera;
  std::vector<std::uint8_t> mask;
};

struct HullBox {
  Eigen::Vector3f lo = Eigen::Vector3f::Zero(), hi = Eigen::Vector3f::Zero();
};

// The box the cameras look into: centred on the point closest (least squares) to every optical
// axis, its half size the median over the cameras of half the smaller image side's extent at
// that point's depth, so that a subject filling the pictures fits inside. Throws
// std::invalid_argument for fewer than two cameras, optical axes that do not meet in front of
// the cameras (all parallel), or cameras of non-positive size or focal length.
HullBox camera_look_box(const std::vector<Camera>& cameras);

struct VisualHullOptions {
  int resolution = 160;  // grid nodes along the box's longest side (>= 8)
  // A node seen (in front of the camera, inside its picture) by fewer views than this is
  // carved: the region no view or only one view constrains is not part of the hull.
  int min_views = 2;
};

struct VisualHull {
  geom::ScalarGrid field;  // signed distance to the carved solid, metres, negative inside
  MeshData surface;        // closed boundary of the solid, outward normals, no labels
  std::size_t solid_nodes = 0;
};

// Carves the box's grid: a node stays when at least min_views views see it and every view that
// sees it puts it inside its mask. Deterministic for any thread count. Throws
// std::invalid_argument for no views, a mask whose size differs from its camera's, a box that
// is empty or not finite, bad options, and a hull without any solid node (masks that are empty
// or cameras that do not look at a common subject).
VisualHull carve_visual_hull(const std::vector<SilhouetteView>& views, const HullBox& box,
                             const VisualHullOptions& options = {});

}  // namespace ss
