#pragma once
// STL triangle meshes (read only), ASCII or binary. STL stores every triangle with its own three
// corners; identical corners (bit for bit, -0 and +0 alike) are welded into one vertex so the
// mesh is connected. Units as stored (STL has none; callers guess or are told).
#include "core/io/mesh_soup.hpp"

#include <cstdint>
#include <filesystem>
#include <span>

namespace ss {

// Parses STL bytes; `name` is used in errors. Binary when the size is exactly 84 + 50 x the
// triangle count of the header, ASCII when the text starts with "solid" (facet / outer loop /
// vertex x y z / endloop / endfacet records; facet normals are ignored and recomputed).
// Degenerate triangles (two corners welded together) are dropped. Throws FileError (name@offset
// for binary, name:line for ASCII) for truncated or over-long binary files, malformed records,
// non-finite coordinates and files without a triangle.
MeshSoup parse_stl(std::span<const std::uint8_t> bytes, const std::filesystem::path& name);

}  // namespace ss
