#pragma once
// Triangle meshes from single depth images (seed 002 §8): foreground by depth and amplitude
// thresholds, a grid triangulation of the pixel quads, sliver faces removed.
#include "core/scan/tof_capture.hpp"
#include "core/scan/view_mesh.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace ss::scan {

struct DepthMeshOptions {
  float min_depth = 0.3f;       // metres; nearer returns are not foreground
  float max_depth = 2.5f;       // metres; farther returns (the room) are not foreground
  float min_amplitude = 0.05f;  // weaker returns are not foreground (amplitude in [0, 1])
  // A face whose longest edge exceeds this fraction of its mean depth is a depth jump between
  // two surfaces, not a surface: rejected. 0.03 at 1 m is about 6 pixel spacings of an SR4000.
  float max_edge_over_depth = 0.03f;
  // Faces whose normal makes a larger angle (radians) with the ray to the camera are rejected:
  // at grazing incidence the depth is mostly mixed pixels. Must be below pi/2.
  float max_view_angle = 1.40f;
};

// The camera-frame point of pixel (u, v) at depth z (metres along the optical axis), through
// the pixel centre as documented in TofIntrinsics.
Eigen::Vector3f back_project(const TofIntrinsics& intrinsics, int u, int v, float depth);

// Per pixel 1 when the frame's return passes the depth and amplitude thresholds. Non-finite
// depth or amplitude is no return. Throws std::invalid_argument when the images do not have
// width x height entries.
std::vector<std::uint8_t> foreground_mask(const TofIntrinsics& intrinsics, const TofFrame& frame,
                                          const DepthMeshOptions& options = {});

// Triangulates a depth image in which 0 marks pixels that are not surface: each 2x2 quad with
// four valid corners gives two triangles (split along the shorter 3-D diagonal), faces failing
// the sliver tests are dropped and unreferenced vertices removed. Triangles are
// counter-clockwise seen from the camera and vertex normals (area-weighted face normals) point
// towards it. `amplitude` and `variance` (per pixel, may be empty) fill the per-vertex
// attributes, otherwise 0; `hair` is all 0. Throws std::invalid_argument on size mismatches.
ViewMesh triangulate_depth(const TofIntrinsics& intrinsics, const std::vector<float>& depth,
                           const std::vector<float>& amplitude, const std::vector<float>& variance,
                           const DepthMeshOptions& options = {});

// The mesh of one frame: its foreground pixels triangulated as above, amplitude per vertex,
// variance 0.
ViewMesh depth_mesh(const TofIntrinsics& intrinsics, const TofFrame& frame,
                    const DepthMeshOptions& options = {});

// Throws std::invalid_argument (naming `what`) unless the intrinsics describe a usable camera.
void check_intrinsics(const TofIntrinsics& intrinsics, const std::string& what);

}  // namespace ss::scan
