#pragma once
// Geometry read from glTF 2.0 (.gltf with embedded or neighbouring buffers, or binary .glb):
// the TRIANGLES primitives of every mesh the default scene shows, and its LINES / LINE_STRIP
// primitives as strands, each with its node's world transform applied. Units and axes as stored
// (glTF says metres, y up; callers still guess from the size). Images are never decoded.
#include "core/io/mesh_soup.hpp"
#include "core/scene/strand_set.hpp"

#include <cstddef>
#include <filesystem>

namespace ss {

struct GltfGeometry {
  MeshSoup triangles;     // all TRIANGLES primitives, vertices not shared between primitives
  StrandSetData strands;  // polylines of the line primitives, COLOR_0 kept when every one has it
  std::size_t skipped_primitives = 0;  // points, triangle strips and fans
};

// Reads the default scene (the first when none is named; every root node when the file has no
// scene). Accessors of any component type are read (normalised integers scaled as the spec
// says), with byte strides and sparse substitutions applied. LINES segments join into one
// strand while each starts where the previous ended (same index or the same position). Throws
// FileError naming the file for unreadable JSON or GLB chunks (header and chunk lengths checked
// before parsing), accessors that reach past their buffers, indices out of range, node cycles
// and non-finite positions or transforms.
GltfGeometry read_gltf_geometry(const std::filesystem::path& path);

// The triangles of read_gltf_geometry; throws FileError when the file has none.
MeshSoup read_gltf_triangles(const std::filesystem::path& path);
// The strands of read_gltf_geometry; throws FileError when the file has no line primitive.
StrandSetData read_gltf_strands(const std::filesystem::path& path);

}  // namespace ss
