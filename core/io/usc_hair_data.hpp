#pragma once
// USC-HairSalon .data strands (little endian, no header): i32 strand count, then per strand an
// i32 point count and that many f32 x, y, z (metres). CT2Hair's .bin is the same layout with
// 7 f32 per point: x, y, z and 4 values this reader ignores.
#include "core/scene/strand_set.hpp"

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace ss {

// Parses .data bytes (`floats_per_point` 3) or CT2Hair .bin bytes (7); `name` is used in errors.
// Single-point strands (bald spots) are kept. Throws FileError (name@offset) on a truncated
// file, negative or zero counts, counts larger than the file can hold, non-finite coordinates
// or trailing bytes.
StrandSetData parse_usc_hair_data(std::span<const std::uint8_t> bytes,
                                  const std::filesystem::path& name, int floats_per_point = 3);
StrandSetData read_usc_hair_data(const std::filesystem::path& path);
StrandSetData read_ct2hair_bin(const std::filesystem::path& path);

// The .data (3) or .bin (7, the extra values written as 0) bytes of `strands`; colours and
// thickness are not stored. Throws FileError naming `name` for invalid strands or counts that
// do not fit an i32.
std::vector<std::uint8_t> usc_hair_data_bytes(const StrandSetData& strands,
                                              const std::filesystem::path& name,
                                              int floats_per_point = 3);
// Atomic writes.
void write_usc_hair_data(const std::filesystem::path& path, const StrandSetData& strands);
void write_ct2hair_bin(const std::filesystem::path& path, const StrandSetData& strands);

}  // namespace ss
