#include "core/io/strand_ply.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>

namespace ss {

static_assert(std::endian::native == std::endian::little, "the PLY reader assumes little endian");

namespace {

enum class Type { I8, U8, I16, U16, I32, U32, F32, F64 };

std::size_t size_of(Type t) {
  switch (t) {
    case Type::I8:
    case Type::U8:
      return 1;
    case Type::I16:
    case Type::U16:
      return 2;
    case Type::I32:
    case Type::U32:
    case Type::F32:
      return 4;
    case Type::F64:
      return 8;
  }
  return 0;
}

bool is_float(Type t) {
  return t == Type::F32 || t == Type::F64;
}

bool parse_type(std::string_view s, Type* t) {
  static const std::pair<std::string_view, Type> kNames[] = {
      {"char", Type::I8},   {"int8", Type::I8},     {"uchar", Type::U8},   {"uint8", Type::U8},
      {"short", Type::I16}, {"int16", Type::I16},   {"ushort", Type::U16}, {"uint16", Type::U16},
      {"int", Type::I32},   {"int32", Type::I32},   {"uint", Type::U32},   {"uint32", Type::U32},
      {"float", Type::F32}, {"float32", Type::F32}, {"double", Type::F64}, {"float64", Type::F64}};
  for (const auto& [n, v] : kNames)
    if (n == s) return *t = v, true;
  return false;
}

struct Property {
  std::string name;
  Type type = Type::F32;
  bool list = false;
  Type count_type = Type::U8;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> props;
  std::size_t line = 0;  // header line declaring it

  int find(std::string_view n) const {
    for (std::size_t i = 0; i < props.size(); ++i)
      if (props[i].name == n && !props[i].list) return static_cast<int>(i);
    return -1;
  }
};

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

// Reads the values of a PLY body one at a time, ASCII or binary, and knows where it is.
class Body {
 public:
  Body(std::span<const std::uint8_t> bytes, std::size_t at, std::size_t line, bool ascii,
       const std::filesystem::path& name)
      : b_(bytes), at_(at), line_(line), ascii_(ascii), name_(name) {}

  struct Mark {
    std::size_t at, line;
  };
  Mark mark() {
    if (ascii_) skip_space();
    return {at_, line_};
  }
  [[noreturn]] void fail(const Mark& m, const std::string& msg) const {
    if (ascii_) throw FileError::at_line(name_, m.line, msg);
    throw FileError::at_offset(name_, m.at, msg);
  }
  [[noreturn]] void fail(const std::string& msg) {
    const Mark m = mark();
    fail(m, msg);
  }
  std::size_t remaining() const { return b_.size() - at_; }
  bool at_end() {
    if (ascii_) skip_space();
    return at_ == b_.size();
  }

  double value(Type t) {
    if (ascii_) return ascii_value(t);
    const std::size_t n = size_of(t);
    if (remaining() < n) fail("truncated: file ends inside a value");
    const std::uint8_t* p = b_.data() + at_;
    at_ += n;
    switch (t) {
      case Type::I8:
        return load<std::int8_t>(p);
      case Type::U8:
        return load<std::uint8_t>(p);
      case Type::I16:
        return load<std::int16_t>(p);
      case Type::U16:
        return load<std::uint16_t>(p);
      case Type::I32:
        return load<std::int32_t>(p);
      case Type::U32:
        return load<std::uint32_t>(p);
      case Type::F32:
        return load<float>(p);
      case Type::F64:
        return load<double>(p);
    }
    return 0;
  }

 private:
  template <typename T>
  static T load(const std::uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
  }

  void skip_space() {
    while (at_ < b_.size()) {
      const char c = static_cast<char>(b_[at_]);
      if (c == '\n') {
        ++line_;
      } else if (c != ' ' && c != '\t' && c != '\r') {
        break;
      }
      ++at_;
    }
  }

  double ascii_value(Type t) {
    skip_space();
    if (at_ == b_.size()) fail("truncated: file ends before the last value");
    const char* begin = reinterpret_cast<const char*>(b_.data()) + at_;
    const char* end = begin;
    const char* limit = reinterpret_cast<const char*>(b_.data()) + b_.size();
    while (end < limit && *end != ' ' && *end != '\t' && *end != '\r' && *end != '\n') ++end;
    const std::string_view token(begin, static_cast<std::size_t>(end - begin));
    const char* first = (begin < end && *begin == '+') ? begin + 1 : begin;
    double v = 0;
    if (is_float(t)) {
      if (t == Type::F32) {
        float f = 0;
        const auto r = std::from_chars(first, end, f);
        if (r.ec != std::errc() || r.ptr != end)
          fail("'" + std::string(token) + "' is not a number");
        v = f;
      } else {
        const auto r = std::from_chars(first, end, v);
        if (r.ec != std::errc() || r.ptr != end)
          fail("'" + std::string(token) + "' is not a number");
      }
    } else {
      std::int64_t i = 0;
      const auto r = std::from_chars(first, end, i);
      if (r.ec != std::errc() || r.ptr != end)
        fail("'" + std::string(token) + "' is not an integer");
      const bool is_signed = t == Type::I8 || t == Type::I16 || t == Type::I32;
      const int bits = static_cast<int>(8 * size_of(t));
      const std::int64_t lo = is_signed ? -(std::int64_t{1} << (bits - 1)) : 0;
      const std::int64_t hi =
          is_signed ? (std::int64_t{1} << (bits - 1)) - 1 : (std::int64_t{1} << bits) - 1;
      if (i < lo || i > hi) fail("integer " + std::string(token) + " out of range of its type");
      v = static_cast<double>(i);
    }
    at_ = static_cast<std::size_t>(end - reinterpret_cast<const char*>(b_.data()));
    return v;
  }

  std::span<const std::uint8_t> b_;
  std::size_t at_, line_;
  bool ascii_;
  const std::filesystem::path& name_;
};

// A non-negative whole number that fits an i64, or -1.
std::int64_t whole(double v) {
  if (!(v >= 0) || v > 9.0e15 || std::floor(v) != v) return -1;
  return static_cast<std::int64_t>(v);
}

}  // namespace

StrandSetData parse_strand_ply(std::span<const std::uint8_t> bytes,
                               const std::filesystem::path& name) {
  // ---- header ----
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  std::size_t at = 0, line = 0;
  bool ascii = false, have_format = false, ended = false;
  std::vector<Element> elements;
  while (!ended) {
    if (at >= text.size())
      throw FileError::at_line(name, line + 1, "truncated header: no end_header line");
    const std::size_t nl = text.find('\n', at);
    if (nl == std::string_view::npos)
      throw FileError::at_line(name, line + 1, "truncated header: no end_header line");
    std::string_view l = text.substr(at, nl - at);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    at = nl + 1;
    ++line;
    const auto w = words(l);
    if (line == 1) {
      if (w.size() != 1 || w[0] != "ply") throw FileError::at_line(name, 1, "not a PLY file");
      continue;
    }
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() != 3) throw FileError::at_line(name, line, "malformed format line");
      if (w[1] == "ascii") {
        ascii = true;
      } else if (w[1] == "binary_little_endian") {
        ascii = false;
      } else {
        throw FileError::at_line(name, line, "unsupported PLY format '" + std::string(w[1]) + "'");
      }
      have_format = true;
    } else if (w[0] == "element") {
      Element e;
      std::uint64_t count = 0;
      if (w.size() != 3 || std::from_chars(w[2].data(), w[2].data() + w[2].size(), count).ptr !=
                               w[2].data() + w[2].size())
        throw FileError::at_line(name, line, "malformed element line");
      e.name = std::string(w[1]);
      e.count = count;
      e.line = line;
      elements.push_back(std::move(e));
    } else if (w[0] == "property") {
      if (elements.empty()) throw FileError::at_line(name, line, "property before any element");
      Property p;
      bool ok = false;
      if (w.size() == 3) {
        ok = parse_type(w[1], &p.type);
        p.name = std::string(w[2]);
      } else if (w.size() == 5 && w[1] == "list") {
        p.list = true;
        ok =
            parse_type(w[2], &p.count_type) && !is_float(p.count_type) && parse_type(w[3], &p.type);
        p.name = std::string(w[4]);
      }
      if (!ok) throw FileError::at_line(name, line, "malformed property line");
      elements.back().props.push_back(std::move(p));
    } else if (w[0] == "end_header") {
      ended = true;
    } else {
      throw FileError::at_line(name, line, "unknown header line '" + std::string(w[0]) + "'");
    }
  }
  if (!have_format) throw FileError::at_line(name, line, "header has no format line");

  // Bound every count by the bytes left before allocating anything: a binary record needs at
  // least the sum of its fixed sizes, an ASCII record one character per property.
  const std::uint64_t body_size = bytes.size() - at;
  std::uint64_t minimum = 0;
  for (const Element& e : elements) {
    std::uint64_t per = 0;
    for (const Property& p : e.props) per += ascii ? 1 : size_of(p.list ? p.count_type : p.type);
    if (per == 0 && e.count > 0)
      throw FileError::at_line(name, e.line, "element '" + e.name + "' has no properties");
    if (e.count > 0 && (e.count > body_size / per || minimum + e.count * per > body_size))
      throw FileError::at_line(name, e.line,
                               "element '" + e.name + "' count " + std::to_string(e.count) +
                                   " does not fit in the " + std::to_string(body_size) +
                                   " bytes after the header");
    minimum += e.count * per;
  }

  const Element* vertex = nullptr;
  for (const Element& e : elements)
    if (e.name == "vertex") vertex = &e;
  if (!vertex) throw FileError::at_line(name, line, "no vertex element");
  if (vertex->count > std::numeric_limits<std::uint32_t>::max())
    throw FileError::at_line(name, vertex->line, "more than 2^32 - 1 vertices");
  const int ix = vertex->find("x"), iy = vertex->find("y"), iz = vertex->find("z");
  if (ix < 0 || iy < 0 || iz < 0)
    throw FileError::at_line(name, vertex->line, "vertex element lacks x, y or z");
  const int ir = vertex->find("red"), ig = vertex->find("green"), ib = vertex->find("blue");
  const bool has_color = ir >= 0 && ig >= 0 && ib >= 0;
  const int ithick = vertex->find("thickness");
  const auto P = static_cast<std::size_t>(vertex->count);

  StrandSetData d;
  d.positions.resize(static_cast<Eigen::Index>(P), 3);
  if (has_color) d.colors.resize(static_cast<Eigen::Index>(P), 3);
  if (ithick >= 0) d.thickness.resize(static_cast<Eigen::Index>(P));
  std::vector<std::uint32_t> segments;
  bool have_strands = false, have_edges = false;
  std::vector<bool> edge_seen;
  Body::Mark strand_mark{0, 0}, edge_mark{0, 0};

  // ---- body ----
  Body body(bytes, at, line + 1, ascii, name);
  std::vector<double> vals;
  for (const Element& e : elements) {
    const bool is_vertex = &e == vertex, is_strand = e.name == "strand" && !have_strands,
               is_edge = e.name == "edge" && !have_edges;
    int iseg = -1, iv1 = -1, iv2 = -1;
    if (is_strand) {
      iseg = e.find("nsegs");
      for (std::size_t i = 0; iseg < 0 && i < e.props.size(); ++i)
        if (!e.props[i].list) iseg = static_cast<int>(i);
      if (iseg < 0) throw FileError::at_line(name, e.line, "strand element has no segment count");
      have_strands = true;
      strand_mark = body.mark();
      segments.reserve(static_cast<std::size_t>(e.count));
    }
    if (is_edge) {
      iv1 = e.find("vertex1");
      iv2 = e.find("vertex2");
      if (iv1 < 0 || iv2 < 0)
        throw FileError::at_line(name, e.line, "edge element lacks vertex1 or vertex2");
      have_edges = true;
      edge_mark = body.mark();
      edge_seen.assign(P, false);
    }
    vals.assign(e.props.size(), 0.0);
    for (std::uint64_t r = 0; r < e.count; ++r) {
      const Body::Mark record = body.mark();
      for (std::size_t i = 0; i < e.props.size(); ++i) {
        const Property& p = e.props[i];
        if (!p.list) {
          vals[i] = body.value(p.type);
          continue;
        }
        const std::int64_t n = whole(body.value(p.count_type));
        if (n < 0) body.fail("negative list length");
        if (static_cast<std::uint64_t>(n) > body.remaining() / (ascii ? 1 : size_of(p.type)))
          body.fail("truncated: list longer than the rest of the file");
        for (std::int64_t j = 0; j < n; ++j) body.value(p.type);
      }
      if (is_vertex) {
        const auto row = static_cast<Eigen::Index>(r);
        d.positions(row, 0) = static_cast<float>(vals[ix]);
        d.positions(row, 1) = static_cast<float>(vals[iy]);
        d.positions(row, 2) = static_cast<float>(vals[iz]);
        if (!d.positions.row(row).allFinite())
          body.fail(record, "non-finite coordinate at vertex " + std::to_string(r));
        if (has_color) {
          for (int k = 0; k < 3; ++k) {
            const int pi = k == 0 ? ir : k == 1 ? ig : ib;
            const double c = vals[pi];
            const float v = static_cast<float>(is_float(e.props[pi].type) ? c : c / 255.0);
            if (!std::isfinite(v))
              body.fail(record, "non-finite colour at vertex " + std::to_string(r));
            d.colors(row, k) = v;
          }
        }
        if (ithick >= 0) {
          d.thickness[row] = static_cast<float>(vals[ithick]);
          if (!std::isfinite(d.thickness[row]))
            body.fail(record, "non-finite thickness at vertex " + std::to_string(r));
        }
      } else if (is_strand) {
        const std::int64_t n = whole(vals[iseg]);
        if (n < 0 || n >= std::int64_t{1} << 32)
          body.fail(record, "strand " + std::to_string(r) + " has an invalid segment count");
        segments.push_back(static_cast<std::uint32_t>(n));
      } else if (is_edge) {
        const std::int64_t a = whole(vals[iv1]), b = whole(vals[iv2]);
        if (a < 0 || b < 0 || static_cast<std::uint64_t>(a) >= P ||
            static_cast<std::uint64_t>(b) >= P)
          body.fail(record, "edge " + std::to_string(r) + " refers to a vertex out of range (" +
                                std::to_string(P) + " vertices)");
        const std::int64_t lo = std::min(a, b), hi = std::max(a, b);
        if (hi != lo + 1)
          body.fail(record, "edge " + std::to_string(r) + " joins vertices " + std::to_string(a) +
                                " and " + std::to_string(b) + ", which are not consecutive");
        if (edge_seen[static_cast<std::size_t>(lo)])
          body.fail(record, "edge " + std::to_string(r) + " repeats an earlier edge");
        edge_seen[static_cast<std::size_t>(lo)] = true;
      }
    }
  }
  if (!body.at_end()) body.fail("unexpected data after the last element");

  // ---- strands ----
  d.offsets.push_back(0);
  if (have_strands) {
    std::uint64_t total = 0;
    for (std::uint32_t s : segments) {
      total += std::uint64_t{s} + 1;
      if (total > P) break;
      d.offsets.push_back(static_cast<std::uint32_t>(total));
    }
    if (total != P)
      body.fail(strand_mark,
                "strand segment counts describe " +
                    (total > P ? "more than " + std::to_string(P) : std::to_string(total)) +
                    " vertices, the file has " + std::to_string(P));
  } else {
    if (P % kPlyPointsPerStrand != 0)
      throw FileError::at_line(name, vertex->line,
                               "no strand element and the vertex count " + std::to_string(P) +
                                   " is not a multiple of " + std::to_string(kPlyPointsPerStrand));
    for (std::size_t s = 1; s <= P / kPlyPointsPerStrand; ++s)
      d.offsets.push_back(static_cast<std::uint32_t>(s * kPlyPointsPerStrand));
  }
  if (have_edges) {
    std::size_t s = 0;
    for (std::size_t v = 0; v + 1 < P; ++v) {
      while (d.offsets[s + 1] <= v) ++s;
      const bool inside = v + 1 < d.offsets[s + 1];
      if (inside && !edge_seen[v])
        body.fail(edge_mark, "no edge joins vertices " + std::to_string(v) + " and " +
                                 std::to_string(v + 1) + " of strand " + std::to_string(s));
      if (!inside && edge_seen[v])
        body.fail(edge_mark, "an edge joins vertex " + std::to_string(v) + " of strand " +
                                 std::to_string(s) + " to the next strand");
    }
  }
  return d;
}

StrandSetData read_strand_ply(const std::filesystem::path& path) {
  return parse_strand_ply(read_file_bytes(path), path);
}

std::vector<std::uint8_t> strand_ply_bytes(const StrandSetData& d,
                                           const std::filesystem::path& name) {
  if (const std::string problem = d.validate(); !problem.empty()) throw FileError(name, problem);
  const std::size_t P = d.point_count(), S = d.strand_count();
  if (P > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw FileError(name, "too many points for int edge indices");
  for (std::size_t s = 0; s < S; ++s)
    if (d.strand_size(s) == 0 || d.strand_size(s) > 65536)
      throw FileError(name, "strand " + std::to_string(s) + " has " +
                                std::to_string(d.strand_size(s)) +
                                " points; a ushort segment count holds 1 to 65536");
  const bool color = d.colors.rows() != 0, thick = d.thickness.size() != 0;
  std::string h =
      "ply\nformat binary_little_endian 1.0\ncomment Strand Studio strands, metres, y up\n";
  h += "element vertex " + std::to_string(P) +
       "\nproperty float x\nproperty float y\nproperty float z\n";
  if (color) h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (thick) h += "property float thickness\n";
  h += "element strand " + std::to_string(S) + "\nproperty ushort nsegs\n";
  h += "element edge " + std::to_string(P - S) + "\nproperty int vertex1\nproperty int vertex2\n";
  h += "end_header\n";
  std::vector<std::uint8_t> out(h.begin(), h.end());
  out.reserve(h.size() + P * (12 + (color ? 3 : 0) + (thick ? 4 : 0)) + 2 * S + 8 * (P - S));
  auto put = [&out](const auto v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    out.insert(out.end(), p, p + sizeof(v));
  };
  for (std::size_t i = 0; i < P; ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    for (int k = 0; k < 3; ++k) put(d.positions(r, k));
    if (color)
      for (int k = 0; k < 3; ++k) {
        const float c = std::clamp(d.colors(r, k), 0.0f, 1.0f);
        put(static_cast<std::uint8_t>(std::lround(std::isfinite(c) ? c * 255.0f : 0.0f)));
      }
    if (thick) put(d.thickness[r]);
  }
  for (std::size_t s = 0; s < S; ++s) put(static_cast<std::uint16_t>(d.strand_size(s) - 1));
  for (std::size_t s = 0; s < S; ++s)
    for (std::uint32_t v = d.offsets[s]; v + 1 < d.offsets[s + 1]; ++v) {
      put(static_cast<std::int32_t>(v));
      put(static_cast<std::int32_t>(v + 1));
    }
  return out;
}

void write_strand_ply(const std::filesystem::path& path, const StrandSetData& strands) {
  write_file_atomic(path, std::span<const std::uint8_t>(strand_ply_bytes(strands, path)));
}

}  // namespace ss
