#include "core/io/hair_file.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace ss {

static_assert(std::endian::native == std::endian::little, "the .hair reader assumes little endian");

namespace {

constexpr std::uint32_t kSegmentsBit = 1, kPointsBit = 2, kThicknessBit = 4, kTransparencyBit = 8,
                        kColorsBit = 16;
constexpr std::size_t kHeaderSize = 128;

template <typename T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// Reads `count` finite floats at `offset`; the caller has checked the size.
void load_floats(std::span<const std::uint8_t> bytes, std::uint64_t offset, std::size_t count,
                 float* out, const std::filesystem::path& name, const char* what) {
  if (count == 0) return;  // `out` may be an empty vector's null data()
  // One copy, then a check the compiler can vectorise: the error path is rare.
  std::memcpy(out, bytes.data() + offset, 4 * count);
  bool finite = true;
  for (std::size_t i = 0; i < count; ++i) finite &= std::isfinite(out[i]);
  if (finite) return;
  for (std::size_t i = 0; i < count; ++i)
    if (!std::isfinite(out[i]))
      throw FileError::at_offset(name, offset + 4 * i, std::string("non-finite ") + what);
}

}  // namespace

std::string HairFile::info_text() const {
  std::size_t n = 0;
  while (n < info.size() && info[n] != '\0') ++n;
  return std::string(info.data(), n);
}

void HairFile::set_info_text(const std::string& text) {
  info.fill('\0');
  std::memcpy(info.data(), text.data(), std::min(text.size(), info.size()));
}

HairFile parse_hair_file(std::span<const std::uint8_t> bytes, const std::filesystem::path& name) {
  const std::uint64_t size = bytes.size();
  if (size < 4 || std::memcmp(bytes.data(), "HAIR", 4) != 0)
    throw FileError::at_offset(
        name, 0,
        size < 4 ? "truncated: no HAIR signature" : "not a .hair file (no HAIR signature)");
  if (size < kHeaderSize)
    throw FileError::at_offset(name, size,
                               "truncated header (" + std::to_string(size) + " of 128 bytes)");
  HairFile h;
  const std::uint8_t* p = bytes.data();
  h.hair_count = load<std::uint32_t>(p + 4);
  const std::uint32_t point_count = load<std::uint32_t>(p + 8);
  const std::uint32_t bits = load<std::uint32_t>(p + 12);
  h.default_segments = load<std::uint32_t>(p + 16);
  h.default_thickness = load<float>(p + 20);
  h.default_transparency = load<float>(p + 24);
  for (int k = 0; k < 3; ++k) h.default_color[k] = load<float>(p + 28 + 4 * k);
  std::memcpy(h.info.data(), p + 40, 88);
  if (bits & ~31u)
    throw FileError::at_offset(
        name, 12, "unknown array bits 0x" + [&] {
          char buf[16];
          std::snprintf(buf, sizeof buf, "%x", bits & ~31u);
          return std::string(buf);
        }());
  if (!(bits & kPointsBit)) throw FileError::at_offset(name, 12, "the file has no point array");
  if (!std::isfinite(h.default_thickness) || !std::isfinite(h.default_transparency) ||
      !h.default_color.allFinite())
    throw FileError::at_offset(name, 20, "non-finite default value");
  if (h.hair_count > point_count)
    throw FileError::at_offset(name, 4,
                               "hair count " + std::to_string(h.hair_count) +
                                   " exceeds point count " + std::to_string(point_count));

  // Every size is computed and checked against the file before anything is allocated.
  const std::uint64_t H = h.hair_count, P = point_count;
  std::uint64_t need = kHeaderSize;
  const std::uint64_t seg_at = need;
  if (bits & kSegmentsBit) need += 2 * H;
  const std::uint64_t pts_at = need;
  need += 12 * P;
  const std::uint64_t thick_at = need;
  if (bits & kThicknessBit) need += 4 * P;
  const std::uint64_t transp_at = need;
  if (bits & kTransparencyBit) need += 4 * P;
  const std::uint64_t col_at = need;
  if (bits & kColorsBit) need += 12 * P;
  if (size < need)
    throw FileError::at_offset(name, size,
                               "truncated: header announces " + std::to_string(H) + " strands, " +
                                   std::to_string(P) + " points (" + std::to_string(need) +
                                   " bytes), file has " + std::to_string(size));
  if (size > need)
    throw FileError::at_offset(name, need,
                               std::to_string(size - need) + " unexpected bytes after the arrays");

  if (bits & kSegmentsBit) {
    h.segments.resize(H);
    std::uint64_t total = 0;
    for (std::uint64_t s = 0; s < H; ++s) {
      h.segments[s] = load<std::uint16_t>(p + seg_at + 2 * s);
      total += h.segments[s] + 1u;
    }
    if (total != P)
      throw FileError::at_offset(name, seg_at,
                                 "segment counts describe " + std::to_string(total) +
                                     " points, header says " + std::to_string(P));
  } else if (H * (std::uint64_t{h.default_segments} + 1) != P) {
    throw FileError::at_offset(
        name, 16,
        std::to_string(H) + " strands of " + std::to_string(h.default_segments) +
            " default segments do not make " + std::to_string(P) + " points");
  }
  h.points.resize(static_cast<Eigen::Index>(P), 3);
  load_floats(bytes, pts_at, 3 * P, h.points.data(), name, "point coordinate");
  if (bits & kThicknessBit) {
    h.thickness.resize(P);
    load_floats(bytes, thick_at, P, h.thickness.data(), name, "thickness");
  }
  if (bits & kTransparencyBit) {
    h.transparency.resize(P);
    load_floats(bytes, transp_at, P, h.transparency.data(), name, "transparency");
  }
  if (bits & kColorsBit) {
    h.colors.resize(static_cast<Eigen::Index>(P), 3);
    load_floats(bytes, col_at, 3 * P, h.colors.data(), name, "colour");
  }
  return h;
}

HairFile read_hair_file(const std::filesystem::path& path) {
  const auto bytes = read_file_bytes(path);
  return parse_hair_file(bytes, path);
}

std::vector<std::uint8_t> hair_file_bytes(const HairFile& h, const std::filesystem::path& name) {
  const std::size_t P = h.point_count();
  if (P > 0xffffffffu) throw FileError(name, "too many points for .hair");
  if (h.hair_count > P) throw FileError(name, "more strands than points");
  if (!h.segments.empty() && h.segments.size() != h.hair_count)
    throw FileError(name, "segment array size differs from the hair count");
  std::uint64_t total = 0;
  for (auto s : h.segments) total += s + 1u;
  if (h.segments.empty()) total = std::uint64_t{h.hair_count} * (h.default_segments + 1ull);
  if (total != P) throw FileError(name, "segment counts do not add up to the point count");
  if ((!h.thickness.empty() && h.thickness.size() != P) ||
      (!h.transparency.empty() && h.transparency.size() != P) ||
      (h.colors.rows() != 0 && static_cast<std::size_t>(h.colors.rows()) != P))
    throw FileError(name, "per-point array size differs from the point count");
  std::uint32_t bits = kPointsBit;
  if (!h.segments.empty()) bits |= kSegmentsBit;
  if (!h.thickness.empty()) bits |= kThicknessBit;
  if (!h.transparency.empty()) bits |= kTransparencyBit;
  if (h.colors.rows() != 0) bits |= kColorsBit;

  const std::size_t size = kHeaderSize + 2 * h.segments.size() + 12 * P + 4 * h.thickness.size() +
                           4 * h.transparency.size() + 4 * h.colors.size();
  std::vector<std::uint8_t> out(size);
  std::size_t at = 0;
  auto put = [&](const auto v) {
    std::memcpy(out.data() + at, &v, sizeof v);
    at += sizeof v;
  };
  std::memcpy(out.data(), "HAIR", 4);
  at = 4;
  put(h.hair_count);
  put(static_cast<std::uint32_t>(P));
  put(bits);
  put(h.default_segments);
  put(h.default_thickness);
  put(h.default_transparency);
  for (int k = 0; k < 3; ++k) put(h.default_color[k]);
  std::memcpy(out.data() + at, h.info.data(), h.info.size());
  at += h.info.size();
  for (auto s : h.segments) put(s);
  for (std::size_t i = 0; i < 3 * P; ++i) put(h.points.data()[i]);
  for (float t : h.thickness) put(t);
  for (float t : h.transparency) put(t);
  for (Eigen::Index i = 0; i < h.colors.size(); ++i) put(h.colors.data()[i]);
  return out;
}

void write_hair_file(const std::filesystem::path& path, const HairFile& hair) {
  write_file_atomic(path, std::span<const std::uint8_t>(hair_file_bytes(hair, path)));
}

StrandSetData hair_to_strands(const HairFile& h) {
  HairFile copy = h;
  return hair_to_strands(std::move(copy));
}

StrandSetData hair_to_strands(HairFile&& h) {
  StrandSetData d;
  d.positions = std::move(h.points);
  d.offsets.resize(h.hair_count + 1);
  d.offsets[0] = 0;
  for (std::uint32_t s = 0; s < h.hair_count; ++s) {
    const std::uint32_t segs = h.segments.empty() ? h.default_segments : h.segments[s];
    d.offsets[s + 1] = d.offsets[s] + segs + 1;
  }
  const auto P = d.positions.rows();
  if (h.colors.rows() != 0)
    d.colors = std::move(h.colors);
  else if (h.default_color != Eigen::Vector3f::Ones())
    d.colors = h.default_color.transpose().replicate(P, 1);
  if (!h.thickness.empty())
    d.thickness = 0.5f * Eigen::Map<const Eigen::VectorXf>(h.thickness.data(), P);
  else if (h.default_thickness != 1.0f)
    d.thickness = Eigen::VectorXf::Constant(P, 0.5f * h.default_thickness);
  return d;
}

HairFile hair_from_strands(const StrandSetData& d, const std::string& info) {
  if (const std::string problem = d.validate(); !problem.empty())
    throw std::invalid_argument(problem);
  HairFile h;
  const std::size_t S = d.strand_count();
  if (S > 0xffffffffu || d.point_count() > 0xffffffffu)
    throw std::invalid_argument("too many strands or points for .hair");
  h.hair_count = static_cast<std::uint32_t>(S);
  h.segments.resize(S);
  for (std::size_t s = 0; s < S; ++s) {
    const std::uint32_t n = d.strand_size(s);
    if (n == 0 || n > 65536)
      throw std::invalid_argument("strand " + std::to_string(s) + " has " + std::to_string(n) +
                                  " points; .hair holds 1 to 65536");
    h.segments[s] = static_cast<std::uint16_t>(n - 1);
  }
  h.points = d.positions;
  if (d.thickness.size() != 0) {
    h.thickness.resize(d.point_count());
    for (std::size_t i = 0; i < d.point_count(); ++i)
      h.thickness[i] = 2.0f * d.thickness[static_cast<Eigen::Index>(i)];
  }
  h.colors = d.colors;
  h.set_info_text(info);
  return h;
}

}  // namespace ss
