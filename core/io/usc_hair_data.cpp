#include "core/io/usc_hair_data.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace ss {

static_assert(std::endian::native == std::endian::little, "the .data reader assumes little endian");

namespace {

template <typename T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

template <typename T>
void store(std::vector<std::uint8_t>& out, T v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
  out.insert(out.end(), p, p + sizeof(T));
}

}  // namespace

StrandSetData parse_usc_hair_data(std::span<const std::uint8_t> bytes,
                                  const std::filesystem::path& name, int floats_per_point) {
  const std::uint64_t size = bytes.size(), stride = 4u * static_cast<unsigned>(floats_per_point);
  if (size < 4) throw FileError::at_offset(name, size, "truncated: no strand count");
  const std::int32_t n = load<std::int32_t>(bytes.data());
  if (n < 0) throw FileError::at_offset(name, 0, "negative strand count " + std::to_string(n));
  // Each strand needs at least its count and one point.
  if (static_cast<std::uint64_t>(n) > (size - 4) / (4 + stride))
    throw FileError::at_offset(name, 0,
                               "strand count " + std::to_string(n) + " needs more than the " +
                                   std::to_string(size) + " bytes of the file");
  StrandSetData d;
  d.offsets.reserve(static_cast<std::size_t>(n) + 1);
  d.offsets.push_back(0);
  std::vector<float> xyz;
  std::uint64_t at = 4;
  for (std::int32_t s = 0; s < n; ++s) {
    if (size - at < 4)
      throw FileError::at_offset(name, size,
                                 "truncated: strand " + std::to_string(s) + " of " +
                                     std::to_string(n) + " has no point count");
    const std::int32_t c = load<std::int32_t>(bytes.data() + at);
    if (c < 1)
      throw FileError::at_offset(
          name, at, "strand " + std::to_string(s) + " has point count " + std::to_string(c));
    if (static_cast<std::uint64_t>(c) > (size - at - 4) / stride)
      throw FileError::at_offset(
          name, size,
          "truncated: strand " + std::to_string(s) + " needs " + std::to_string(c) + " points");
    at += 4;
    if (d.offsets.back() >
        std::numeric_limits<std::uint32_t>::max() - static_cast<std::uint32_t>(c))
      throw FileError::at_offset(name, at, "more than 2^32 points");
    for (std::int32_t i = 0; i < c; ++i, at += stride)
      for (int k = 0; k < 3; ++k) {
        const float v = load<float>(bytes.data() + at + 4 * k);
        if (!std::isfinite(v))
          throw FileError::at_offset(name, at + 4 * k,
                                     "non-finite coordinate in strand " + std::to_string(s));
        xyz.push_back(v);
      }
    d.offsets.push_back(d.offsets.back() + static_cast<std::uint32_t>(c));
  }
  if (at != size)
    throw FileError::at_offset(
        name, at,
        std::to_string(size - at) + " unexpected bytes after " + std::to_string(n) + " strands");
  d.positions =
      Eigen::Map<const PointMatrix>(xyz.data(), static_cast<Eigen::Index>(xyz.size() / 3), 3);
  return d;
}

StrandSetData read_usc_hair_data(const std::filesystem::path& path) {
  return parse_usc_hair_data(read_file_bytes(path), path, 3);
}

StrandSetData read_ct2hair_bin(const std::filesystem::path& path) {
  return parse_usc_hair_data(read_file_bytes(path), path, 7);
}

std::vector<std::uint8_t> usc_hair_data_bytes(const StrandSetData& d,
                                              const std::filesystem::path& name,
                                              int floats_per_point) {
  if (const std::string problem = d.validate(); !problem.empty()) throw FileError(name, problem);
  constexpr auto kMax = static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max());
  if (d.strand_count() > kMax) throw FileError(name, "too many strands for the format");
  std::vector<std::uint8_t> out;
  out.reserve(4 + 4 * d.strand_count() + 4 * d.point_count() * floats_per_point);
  store(out, static_cast<std::int32_t>(d.strand_count()));
  for (std::size_t s = 0; s < d.strand_count(); ++s) {
    const std::uint32_t c = d.strand_size(s);
    if (c == 0 || c > kMax)
      throw FileError(name, "strand " + std::to_string(s) + " has " + std::to_string(c) +
                                " points; the format needs at least 1");
    store(out, static_cast<std::int32_t>(c));
    for (std::uint32_t i = d.offsets[s]; i < d.offsets[s + 1]; ++i) {
      for (int k = 0; k < 3; ++k) store(out, d.positions(i, k));
      for (int k = 3; k < floats_per_point; ++k) store(out, 0.0f);
    }
  }
  return out;
}

void write_usc_hair_data(const std::filesystem::path& path, const StrandSetData& strands) {
  write_file_atomic(path, std::span<const std::uint8_t>(usc_hair_data_bytes(strands, path, 3)));
}

void write_ct2hair_bin(const std::filesystem::path& path, const StrandSetData& strands) {
  write_file_atomic(path, std::span<const std::uint8_t>(usc_hair_data_bytes(strands, path, 7)));
}

}  // namespace ss
