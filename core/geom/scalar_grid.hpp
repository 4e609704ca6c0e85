#pragma once
// A scalar field sampled at the nodes of a regular axis-aligned grid (metres), with trilinear
// interpolation. Node (i, j, k) sits at origin + spacing * (i, j, k); values are stored with x
// fastest, then y, then z.
#include <Eigen/Core>

#include <cstddef>
#include <memory>

namespace ss::geom {

struct ScalarGrid {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  float spacing = 0;  // node distance, metres
  int nx = 0, ny = 0, nz = 0;
  std::unique_ptr<float[]> values;  // nx * ny * nz node values

  std::size_t node_count() const {
    return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) *
           static_cast<std::size_t>(nz);
  }
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(nx) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * k);
  }
  Eigen::Vector3f position(int i, int j, int k) const {
    return origin + spacing * Eigen::Vector3f(static_cast<float>(i), static_cast<float>(j),
                                              static_cast<float>(k));
  }
  Eigen::Vector3f box_max() const { return position(nx - 1, ny - 1, nz - 1); }
  bool empty() const { return !values || nx < 2 || ny < 2 || nz < 2; }

  // Sets origin, spacing and size and allocates the values uninitialised (the first writes fault
  // the pages in, so parallel fills spread that cost over the threads). Throws
  // std::invalid_argument for sizes below 2 or a non-positive spacing.
  void allocate(const Eigen::Vector3f& grid_origin, float grid_spacing, int size_x, int size_y,
                int size_z);

  // True when p lies inside the grid's box (boundary included).
  bool contains(const Eigen::Vector3f& p) const;
  // Nearest point of the grid's box to p.
  Eigen::Vector3f clamp(const Eigen::Vector3f& p) const;
  // Trilinear interpolation at p; points outside the box take the value at clamp(p).
  float sample(const Eigen::Vector3f& p) const;
  // The same, and the gradient of the trilinear interpolant (units of the values per metre;
  // zero along an axis on which p was clamped).
  float sample(const Eigen::Vector3f& p, Eigen::Vector3f* gradient) const;
};

}  // namespace ss::geom
