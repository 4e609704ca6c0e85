#pragma once
// Strands as Wavefront OBJ polylines: `v x y z [r g b]` vertices and `l i j k ...` lines, one
// line record per strand (1-based indices; negative indices count back from the last vertex;
// `i/t` forms use the vertex index). Other records (faces, normals, groups) are ignored.
#include "core/scene/strand_set.hpp"

#include <filesystem>
#include <string>
#include <string_view>

namespace ss {

// Parses OBJ text; `name` is used in errors. Each `l` record becomes a strand whose points are
// copies of the vertices it lists (a single index gives a 1-point strand); vertices no line
// uses are dropped. Colours are kept when every vertex has them. Throws FileError (name:line)
// on malformed or non-finite numbers, indices out of range, or a file without `l` records but
// with vertices.
StrandSetData parse_obj_polylines(std::string_view text, const std::filesystem::path& name);
StrandSetData read_obj_polylines(const std::filesystem::path& path);

// OBJ text: a comment, the points of every strand in order as `v` records (with colours when the
// strands have them), then one `l` record per strand. Numbers use the shortest form that reads
// back to the same float. Thickness is not stored. Throws FileError naming `name` for invalid
// strands or empty strands.
std::string obj_polylines_text(const StrandSetData& strands, const std::filesystem::path& name);
// Atomic write.
void write_obj_polylines(const std::filesystem::path& path, const StrandSetData& strands);

}  // namespace ss
