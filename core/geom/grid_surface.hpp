#pragma once
// Node sets on a regular grid turned into fields and closed surfaces: the signed distance of a
// set of inside nodes, and the zero level set of a field as a closed triangle mesh. Metres.
#include "core/geom/scalar_grid.hpp"
#include "core/scene/mesh.hpp"

#include <cstdint>
#include <vector>

namespace ss::geom {

// Fills grid->values (allocated by the caller) with the signed distance of the node set
// `inside` (one flag per node, x fastest), metres, negative inside, from two exact distance
// transforms; the boundary lies half a cell beyond the last inside node. An empty or full set
// gives +/- the grid's size in metres everywhere. Throws std::invalid_argument when
// inside.size() differs from the grid's node count.
void signed_distance_from_inside(const std::vector<std::uint8_t>& inside, ScalarGrid* grid);

// The surface {field = 0} as a closed, oriented mesh (marching cubes, outward normals): exact
// zeros are nudged outward and the grid's border nodes are put outside first, so the result is
// closed even where the negative region touches the border. Vertex and face normals are set;
// no labels. An all-positive field gives an empty mesh.
MeshData closed_surface_of_field(const ScalarGrid& field);

}  // namespace ss::geom
