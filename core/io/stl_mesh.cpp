#include "core/io/stl_mesh.hpp"

#include "core/io/file_error.hpp"
#include "core/io/text_words.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace ss {

namespace {

namespace fs = std::filesystem;

constexpr std::size_t kBinaryHeader = 84;    // 80-byte comment + uint32 triangle count
constexpr std::size_t kBinaryTriangle = 50;  // normal, three corners (12 floats) + uint16

// Welds corners by their exact bits, so shared corners of adjacent facets become one vertex.
class CornerWelder {
 public:
  explicit CornerWelder(MeshSoup& soup) : soup_(soup) {}
  std::uint32_t add(const float p[3]) {
    Key key{};
    for (int d = 0; d < 3; ++d) {
      const float v = p[d] == 0.f ? 0.f : p[d];  // -0 and +0 weld
      std::memcpy(&key.bits[d], &v, 4);
    }
    const auto [it, added] = ids_.try_emplace(key, static_cast<std::uint32_t>(ids_.size()));
    if (added) soup_.xyz.insert(soup_.xyz.end(), {p[0], p[1], p[2]});
    return it->second;
  }
  void reserve(std::size_t corners) { ids_.reserve(corners / 4); }

 private:
  struct Key {
    std::uint32_t bits[3];
    bool operator==(const Key& o) const { return std::memcmp(bits, o.bits, sizeof bits) == 0; }
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = k.bits[0];
      h = h * 0x9E3779B97F4A7C15ull ^ k.bits[1];
      h = h * 0x9E3779B97F4A7C15ull ^ k.bits[2];
      return static_cast<std::size_t>(h ^ (h >> 29));
    }
  };
  MeshSoup& soup_;
  std::unordered_map<Key, std::uint32_t, Hash> ids_;
};

bool finite_coordinate(float v) {
  return std::isfinite(v) && std::abs(v) <= 3.0e38f;
}

MeshSoup parse_binary(std::span<const std::uint8_t> bytes, const fs::path& name,
                      std::uint32_t count) {
  MeshSoup soup;
  CornerWelder welder(soup);
  welder.reserve(3 * static_cast<std::size_t>(count));
  soup.triangles.reserve(count);
  std::vector<std::uint32_t> ids(3);
  for (std::uint32_t t = 0; t < count; ++t) {
    const std::size_t at = kBinaryHeader + kBinaryTriangle * t;
    float corner[9];
    std::memcpy(corner, bytes.data() + at + 12, sizeof corner);
    for (int c = 0; c < 3; ++c) {
      for (int d = 0; d < 3; ++d)
        if (!finite_coordinate(corner[3 * c + d]))
          throw FileError::at_offset(
              name, at + 12 + 12 * c + 4 * d,
              "triangle " + std::to_string(t) + " has a non-finite coordinate");
      ids[static_cast<std::size_t>(c)] = welder.add(corner + 3 * c);
    }
    add_polygon(soup, ids, t);
  }
  return soup;
}

bool parse_float(std::string_view s, float* v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

MeshSoup parse_ascii(std::span<const std::uint8_t> bytes, const fs::path& name) {
  MeshSoup soup;
  CornerWelder welder(soup);
  std::vector<std::uint32_t> ids;
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  std::size_t pos = 0, line = 0, facet = 0;
  bool in_loop = false;
  while (pos < text.size()) {
    const TextLine l = text_line(text, pos);
    const auto w = split_words(text.substr(pos, l.end - pos));
    pos = l.next;
    ++line;
    if (w.empty()) continue;
    if (w[0] == "outer") {
      if (in_loop) throw FileError::at_line(name, line, "'outer loop' inside a loop");
      in_loop = true;
      ids.clear();
    } else if (w[0] == "vertex") {
      float p[3];
      if (!in_loop) throw FileError::at_line(name, line, "'vertex' outside 'outer loop'");
      if (w.size() != 4) throw FileError::at_line(name, line, "vertex without 3 coordinates");
      for (int d = 0; d < 3; ++d)
        if (!parse_float(w[1 + static_cast<std::size_t>(d)], &p[d]) || !finite_coordinate(p[d]))
          throw FileError::at_line(
              name, line,
              "bad vertex coordinate " + quote_token(w[1 + static_cast<std::size_t>(d)]));
      ids.push_back(welder.add(p));
    } else if (w[0] == "endloop") {
      if (!in_loop) throw FileError::at_line(name, line, "'endloop' without 'outer loop'");
      if (ids.size() < 3)
        throw FileError::at_line(name, line, "a facet with fewer than 3 vertices");
      add_polygon(soup, ids, facet++);
      in_loop = false;
    } else if (w[0] != "solid" && w[0] != "facet" && w[0] != "endfacet" && w[0] != "endsolid") {
      throw FileError::at_line(name, line, "unexpected " + quote_token(w[0]));
    }
  }
  if (in_loop) throw FileError::at_line(name, line, "the file ends inside a facet (truncated?)");
  return soup;
}

}  // namespace

MeshSoup parse_stl(std::span<const std::uint8_t> bytes, const fs::path& name) {
  const bool text = bytes.size() >= 5 && std::memcmp(bytes.data(), "solid", 5) == 0;
  std::uint32_t count = 0;
  if (bytes.size() >= kBinaryHeader) std::memcpy(&count, bytes.data() + 80, 4);
  const std::uint64_t binary_size = kBinaryHeader + std::uint64_t{kBinaryTriangle} * count;
  MeshSoup soup;
  // Binary files may start with "solid" too: the size decides first.
  if (bytes.size() >= kBinaryHeader && binary_size == bytes.size()) {
    soup = parse_binary(bytes, name, count);
  } else if (text) {
    soup = parse_ascii(bytes, name);
  } else if (bytes.size() < kBinaryHeader) {
    throw FileError::at_offset(name, bytes.size(),
                               "truncated binary STL: " + std::to_string(bytes.size()) +
                                   " bytes, shorter than the 84-byte header");
  } else {
    throw FileError::at_offset(name, std::min<std::uint64_t>(binary_size, bytes.size()),
                               "binary STL of " + std::to_string(count) + " triangles needs " +
                                   std::to_string(binary_size) + " bytes but the file has " +
                                   std::to_string(bytes.size()) +
                                   (binary_size > bytes.size() ? " (truncated)" : ""));
  }
  if (soup.triangles.empty()) throw FileError(name, "no triangles (a mesh needs faces)");
  return soup;
}

}  // namespace ss
