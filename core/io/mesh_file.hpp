#pragma once
// Triangle meshes with per-vertex region labels in files: PLY (read: ASCII and
// binary_little_endian; write: binary little endian), Wavefront OBJ (read and write; no labels),
// STL (read: ASCII and binary, identical corners welded; core/io/stl_mesh.hpp) and glTF 2.0
// (read: .gltf / .glb TRIANGLES of the default scene, node transforms applied;
// core/io/gltf_import.hpp). Units as stored (callers convert: core/io/scene_import.hpp). The
// formats are the rows of file_formats() (core/io/file_formats.hpp).
#include "core/scene/mesh.hpp"

#include <filesystem>

namespace ss {

// Reads a mesh by extension (.ply, .obj, .stl, .gltf, .glb, any case). PLY: a vertex element with
// x, y, z (float or double) and optionally an integer `label` (RegionLabel values), a face element
// with a `vertex_indices` (or `vertex_index`) list; other elements and properties are skipped. OBJ:
// `v` and `f` records (v, v/vt, v//vn and v/vt/vn, negative indices relative); other records
// are ignored. Polygons are split into fans. Labels are kept only when every vertex has one.
// Vertex and face normals are computed. Throws FileError (file:line for headers and text,
// file@offset in binary bodies) for unknown extensions, malformed or truncated files, counts the
// file cannot hold, non-finite coordinates, indices out of range, labels above 255, and faces
// that would make the mesh non-manifold. STL and glTF: see parse_stl and read_gltf_geometry.
MeshData read_mesh_file(const std::filesystem::path& path);

// Writes a mesh atomically by extension: .ply binary little endian (float x, y, z, uchar label
// when the mesh has labels, face uchar/int vertex_indices), or .obj (v and f records). Throws
// FileError for unknown extensions, non-finite positions or I/O errors.
void write_mesh_file(const std::filesystem::path& path, const MeshData& mesh);

// True when the extension of `path` is one read_mesh_file knows (.gltf and .glb too, though such
// a file may hold only strands: read_mesh_file then says so).
bool is_mesh_file(const std::filesystem::path& path);
// True when write_mesh_file can write the extension of `path` (.ply, .obj).
bool is_mesh_write_file(const std::filesystem::path& path);

}  // namespace ss
