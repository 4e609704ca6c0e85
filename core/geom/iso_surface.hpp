#pragma once
// Closed triangle meshes of the zero level set of a sampled scalar field.
#include "core/geom/scalar_grid.hpp"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace ss::geom {

struct IsoSurface {
  std::vector<Eigen::Vector3f> points;        // metres, on cell edges of the grid
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise seen from the positive side
};

// The surface {f = 0} between the negative (inside) and positive (outside) nodes of `grid`, by
// marching cubes with a table that keeps the inside corners of an ambiguous cube face apart, so
// neighbouring cubes agree and the result is a closed, oriented 2-manifold whenever no node value
// is exactly 0 and every node on the grid's boundary is positive (callers nudge zeros off and pad
// their grids). Each vertex lies on a crossing cell edge at the linear zero of the two node
// values (kept 1e-3 of a cell away from the nodes). Vertex and triangle order depend only on the
// values (blocks of 4^3 nodes in z, y, x order), so the output is identical for any thread count.
// Throws std::invalid_argument for an empty grid.
IsoSurface extract_iso_surface(const ScalarGrid& grid);

}  // namespace ss::geom
