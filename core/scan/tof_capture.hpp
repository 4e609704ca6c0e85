#pragma once
// A time-of-flight capture: views of a person turning in front of one depth camera, each a burst
// of depth + amplitude frames, and optionally the simulator's ground truth. On disk it is a
// folder documented in docs/scan-format.md; real recordings in that layout load the same way.
#include "core/scene/mesh.hpp"

#include <Eigen/Geometry>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace ss::scan {

// Pinhole intrinsics of the depth camera. Camera coordinates as COLMAP: x right, y down, the
// camera looks down +z. Pixel (u, v) covers [u, u+1) x [v, v+1); cx, cy are measured from the
// top-left pixel corner, so the centre of pixel (u, v) back-projects along
// ((u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1).
struct TofIntrinsics {
  int width = 0, height = 0;              // pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels
};

// One frame: row-major images of width x height. depth_m is the distance along the optical axis
// (camera z) in metres, 0 where the camera gave no return; amplitude is the returned signal
// strength scaled to [0, 1].
struct TofFrame {
  std::vector<float> depth_m;
  std::vector<float> amplitude;
};

struct TofView {
  std::string name;  // folder name of the view, e.g. "view_00"
  TofIntrinsics intrinsics;
  std::vector<TofFrame> frames;
};

// What the simulator knows: the undeformed surface of body and hair (closed, labels Hair where
// the hair forms the surface, the head's labels elsewhere) in world coordinates, and per view
// the true world-to-camera pose at the view's first frame.
struct TofTruth {
  MeshData surface;
  std::vector<Eigen::Isometry3d> world_to_camera;
};

struct TofCapture {
  std::vector<TofView> views;
  std::optional<TofTruth> truth;
};

}  // namespace ss::scan
