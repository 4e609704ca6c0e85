#pragma once
// The temporal average mesh of one view (seed 002 §4): a triangulated depth image in the view's
// camera coordinates, with per-vertex statistics over the frames it was averaged from.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace ss::scan {

struct ViewMesh {
  int width = 0, height = 0;                  // the depth image the mesh was built on
  std::vector<Eigen::Vector3f> points;        // camera coordinates of the view, metres
  std::vector<Eigen::Vector3f> normals;       // unit, pointing towards the camera
  std::vector<std::array<int, 3>> triangles;  // indices into points, counter-clockwise seen
                                              // from the camera
  std::vector<int> pixel;                     // per vertex, its pixel v * width + u
  std::vector<float> depth_variance;          // per vertex, temporal variance of depth, m^2
  std::vector<float> amplitude;               // per vertex, mean amplitude in [0, 1]
  std::vector<std::uint8_t> hair;             // per vertex, 1 in the hair region, else 0

  std::size_t size() const { return points.size(); }
};

}  // namespace ss::scan
