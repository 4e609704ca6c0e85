#pragma once
// Strands in PLY files (ASCII or binary_little_endian). Three dialects are read:
//  (a) a vertex element (x, y, z, optional red/green/blue[/alpha]) and nothing else: each run of
//      kPlyPointsPerStrand consecutive vertices is a strand (Neural Haircut);
//  (b) the same with normals nx, ny, nz, which are ignored (Gaussian Haircut);
//  (c) vertex, `strand` (one integer per strand: its segment count) and `edge` (vertex1,
//      vertex2) elements: strand s is the next segments+1 consecutive vertices; the edges must be
//      exactly the segments of those chains.
// Other elements and properties are skipped. Colours are uchar (divided by 255) or float.
#include "core/scene/strand_set.hpp"

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace ss {

constexpr std::uint32_t kPlyPointsPerStrand = 100;

// Parses PLY bytes; `name` is used in errors. Throws FileError (name:line in the header or an
// ASCII body, name@offset in a binary body) on malformed headers, unsupported formats, counts
// the file cannot hold, truncation, non-finite coordinates, segment counts that do not add up to
// the vertex count, vertex counts that are not a multiple of kPlyPointsPerStrand (dialects a, b),
// or edges that are out of range or not the chains of the strands. A vertex property named
// `thickness` (a radius) is read too.
StrandSetData parse_strand_ply(std::span<const std::uint8_t> bytes,
                               const std::filesystem::path& name);
StrandSetData read_strand_ply(const std::filesystem::path& path);

// Dialect (c), binary little endian: vertex (float x, y, z; uchar red, green, blue when the
// strands have colours; float thickness when they have it), strand (ushort nsegs), edge
// (int vertex1, vertex2). Throws FileError naming `name` for invalid strands, strands of 0 or
// more than 65536 points, or more than 2^31 - 1 points.
std::vector<std::uint8_t> strand_ply_bytes(const StrandSetData& strands,
                                           const std::filesystem::path& name);
// Atomic write.
void write_strand_ply(const std::filesystem::path& path, const StrandSetData& strands);

}  // namespace ss
