#pragma once
// Cem Yuksel's .hair format (little endian): a 128-byte header, then the optional arrays
// segments (u16 per strand), points (3 f32 per point), thickness, transparency and colours
// (3 f32 per point), each present when its bit of the header is set. The layout is in
// docs/strand-formats.md.
#include "core/scene/strand_set.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace ss {

// A .hair file as stored. An array missing from the file is empty here; the header defaults
// stand in for it.
struct HairFile {
  std::uint32_t hair_count = 0;
  std::vector<std::uint16_t> segments;  // hair_count entries, or empty: default_segments each
  PointMatrix points;                   // point_count x 3, file units (usually cm, z up)
  std::vector<float> thickness;         // point_count entries or empty
  std::vector<float> transparency;      // point_count entries or empty
  PointMatrix colors;                   // point_count x 3 or empty
  std::uint32_t default_segments = 0;
  float default_thickness = 1.0f;
  float default_transparency = 0.0f;
  Eigen::Vector3f default_color = Eigen::Vector3f::Ones();
  std::array<char, 88> info{};  // free text, NUL padded

  std::size_t point_count() const { return static_cast<std::size_t>(points.rows()); }
  // The info field up to its first NUL.
  std::string info_text() const;
  void set_info_text(const std::string& text);  // truncated to 88 bytes
};

// Parses the bytes of a .hair file; `name` is used in errors. Throws FileError (name@offset) on
// a short or oversized file, a bad magic, unknown array bits, a file without points, segment
// counts that do not add up to the point count, or non-finite numbers.
HairFile parse_hair_file(std::span<const std::uint8_t> bytes, const std::filesystem::path& name);
HairFile read_hair_file(const std::filesystem::path& path);

// The bytes of `hair`; a header bit is set for each non-empty array. Throws FileError naming
// `name` when array sizes disagree.
std::vector<std::uint8_t> hair_file_bytes(const HairFile& hair, const std::filesystem::path& name);
// Writes atomically.
void write_hair_file(const std::filesystem::path& path, const HairFile& hair);

// Strands of a .hair file in file units and axes. Per-point colours come from the colour array,
// or from the default colour when it is not white; thickness (a diameter in .hair) becomes a
// radius (half of it), from the array or from a default other than 1. Transparency is dropped.
StrandSetData hair_to_strands(const HairFile& hair);
// The same, taking the arrays over instead of copying them (big files).
StrandSetData hair_to_strands(HairFile&& hair);
// A .hair file holding `strands` with a segment array, and thickness (2 x radius) and colour
// arrays when the strands have them. Throws std::invalid_argument for strands of 0 or more than
// 65536 points, or for strands that fail StrandSetData::validate().
HairFile hair_from_strands(const StrandSetData& strands, const std::string& info = {});

}  // namespace ss
