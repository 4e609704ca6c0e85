#include "core/io/obj_polylines.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/text_words.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <vector>

namespace ss {

namespace {

// std::errc() when all of `s` is a float.
std::errc to_float(std::string_view s, float* v) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ptr == s.data() + s.size() ? r.ec : std::errc::invalid_argument;
}

void append_float(std::string& out, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

}  // namespace

StrandSetData parse_obj_polylines(std::string_view text, const std::filesystem::path& name) {
  std::vector<float> xyz, rgb;
  bool all_colored = true;
  std::vector<std::uint32_t> index;  // vertex of every strand point, strand after strand
  std::vector<std::uint32_t> offsets{0};
  std::size_t line_no = 0, at = 0;
  while (at < text.size()) {
    const TextLine l = text_line(text, at);
    std::string_view line = text.substr(at, l.end - at);
    at = l.next;
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string_view::npos)
      line = line.substr(0, hash);
    const auto w = split_words(line);
    if (w.empty()) continue;
    if (w[0] == "v") {
      // x y z, x y z w, or x y z r g b
      if (w.size() != 4 && w.size() != 5 && w.size() != 7)
        throw FileError::at_line(name, line_no,
                                 "a v record needs 3 coordinates (and optionally w or r g b)");
      float v[6];
      for (std::size_t k = 1; k < w.size() && k <= 6; ++k) {
        if (const std::errc ec = to_float(w[k], &v[k - 1]); ec != std::errc())
          throw FileError::at_line(name, line_no, number_problem(w[k], ec));
        if (!std::isfinite(v[k - 1]))
          throw FileError::at_line(name, line_no, "non-finite number " + quote_token(w[k]));
      }
      if (xyz.size() / 3 >= std::numeric_limits<std::uint32_t>::max())
        throw FileError::at_line(name, line_no, "more than 2^32 - 1 vertices");
      xyz.insert(xyz.end(), v, v + 3);
      if (w.size() == 7)
        rgb.insert(rgb.end(), v + 3, v + 6);
      else
        all_colored = false;
    } else if (w[0] == "l") {
      if (w.size() < 2) throw FileError::at_line(name, line_no, "an l record needs vertex indices");
      const std::int64_t nv = static_cast<std::int64_t>(xyz.size() / 3);
      for (std::size_t k = 1; k < w.size(); ++k) {
        std::string_view tok = w[k].substr(0, w[k].find('/'));
        std::int64_t i = 0;
        const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), i);
        if (r.ec != std::errc() || r.ptr != tok.data() + tok.size() || i == 0)
          throw FileError::at_line(name, line_no, quote_token(w[k]) + " is not a vertex index");
        const std::int64_t v = i > 0 ? i - 1 : nv + i;
        if (v < 0 || v >= nv)
          throw FileError::at_line(name, line_no,
                                   "vertex index " + std::to_string(i) + " out of range (" +
                                       std::to_string(nv) + " vertices so far)");
        if (index.size() >= std::numeric_limits<std::uint32_t>::max())
          throw FileError::at_line(name, line_no, "more than 2^32 - 1 strand points");
        index.push_back(static_cast<std::uint32_t>(v));
      }
      offsets.push_back(static_cast<std::uint32_t>(index.size()));
    }
  }
  if (offsets.size() == 1 && !xyz.empty())
    throw FileError::at_line(name, line_no, "vertices but no l (polyline) records");
  StrandSetData d;
  d.offsets = std::move(offsets);
  const auto P = static_cast<Eigen::Index>(index.size());
  d.positions.resize(P, 3);
  const bool color = all_colored && !rgb.empty();
  if (color) d.colors.resize(P, 3);
  for (Eigen::Index i = 0; i < P; ++i)
    for (int k = 0; k < 3; ++k) {
      d.positions(i, k) = xyz[3 * std::size_t{index[i]} + k];
      if (color) d.colors(i, k) = rgb[3 * std::size_t{index[i]} + k];
    }
  return d;
}

StrandSetData read_obj_polylines(const std::filesystem::path& path) {
  const auto bytes = read_file_bytes(path);
  return parse_obj_polylines(
      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path);
}

std::string obj_polylines_text(const StrandSetData& d, const std::filesystem::path& name) {
  if (const std::string problem = d.validate(); !problem.empty()) throw FileError(name, problem);
  const bool color = d.colors.rows() != 0;
  std::string out = "# Strand Studio strands: " + std::to_string(d.strand_count()) + " strands, " +
                    std::to_string(d.point_count()) + " points, metres, y up\n";
  out.reserve(out.size() + d.point_count() * (color ? 60 : 36) + d.point_count() * 8);
  for (std::size_t i = 0; i < d.point_count(); ++i) {
    out += 'v';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_float(out, d.positions(static_cast<Eigen::Index>(i), k));
    }
    if (color)
      for (int k = 0; k < 3; ++k) {
        out += ' ';
        append_float(out, d.colors(static_cast<Eigen::Index>(i), k));
      }
    out += '\n';
  }
  for (std::size_t s = 0; s < d.strand_count(); ++s) {
    if (d.strand_size(s) == 0)
      throw FileError(name, "strand " + std::to_string(s) + " has no points");
    out += 'l';
    for (std::uint32_t v = d.offsets[s]; v < d.offsets[s + 1]; ++v) {
      out += ' ';
      out += std::to_string(std::uint64_t{v} + 1);
    }
    out += '\n';
  }
  return out;
}

void write_obj_polylines(const std::filesystem::path& path, const StrandSetData& strands) {
  write_file_atomic(path, obj_polylines_text(strands, path));
}

}  // namespace ss
