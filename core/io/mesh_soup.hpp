#pragma once
// Triangles as the mesh readers collect them, before they become an OpenMesh mesh: flat
// positions, optional labels and the file's face number of each triangle (for errors).
#include "core/scene/mesh.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace ss {

struct MeshSoup {
  std::vector<float> xyz;         // 3 per vertex, in the file's units
  std::vector<long long> labels;  // per vertex, -1 where a vertex has none; may be empty
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::size_t> triangle_source;  // face number in the file, for errors

  std::size_t vertex_count() const { return xyz.size() / 3; }
};

// Splits polygon `ids` (face number `face` of the file) into a fan; polygons repeating a vertex
// are dropped (they have no area and OpenMesh cannot hold them).
void add_polygon(MeshSoup& soup, const std::vector<std::uint32_t>& ids, std::size_t face);

// The mesh of the soup with normals, labels kept when every vertex has one. Faces wound against
// their neighbours are turned to agree with most faces of their piece (as files from
// modelling tools often have them; the surface is the same). Throws FileError naming `path` for
// a face that would make the mesh non-manifold.
MeshData mesh_from_soup(const MeshSoup& soup, const std::filesystem::path& path);

}  // namespace ss
