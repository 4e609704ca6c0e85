#include "core/io/strand_ply.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/ply_reader.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>

namespace ss {

namespace {

// A non-negative whole number that fits an i64, or -1.
std::int64_t whole(double v) {
  if (!(v >= 0) || v > 9.0e15 || std::floor(v) != v) return -1;
  return static_cast<std::int64_t>(v);
}

// The vertex element and the columns parse_strand_ply reads from it.
struct VertexColumns {
  const PlyElement* element = nullptr;
  int x = -1, y = -1, z = -1;
  int red = -1, green = -1, blue = -1;
  bool color = false;
  int thickness = -1;
};

VertexColumns vertex_columns(const PlyHeader& header, const std::filesystem::path& name) {
  VertexColumns c;
  for (const PlyElement& e : header.elements)
    if (e.name == "vertex") c.element = &e;
  if (!c.element) throw FileError::at_line(name, header.lines, "no vertex element");
  const PlyElement& v = *c.element;
  if (v.count > std::numeric_limits<std::uint32_t>::max())
    throw FileError::at_line(name, v.line, "more than 2^32 - 1 vertices");
  c.x = v.find("x"), c.y = v.find("y"), c.z = v.find("z");
  if (c.x < 0 || c.y < 0 || c.z < 0)
    throw FileError::at_line(name, v.line, "vertex element lacks x, y or z");
  c.red = v.find("red"), c.green = v.find("green"), c.blue = v.find("blue");
  c.color = c.red >= 0 && c.green >= 0 && c.blue >= 0;
  c.thickness = v.find("thickness");
  return c;
}

// Vertex r's position, colour (integers scaled from 0..255) and thickness from its values.
void store_vertex(const VertexColumns& c, const std::vector<double>& vals, std::uint64_t r,
                  PlyBody& body, const PlyBody::Mark& record, StrandSetData* d) {
  const auto row = static_cast<Eigen::Index>(r);
  d->positions(row, 0) = static_cast<float>(vals[c.x]);
  d->positions(row, 1) = static_cast<float>(vals[c.y]);
  d->positions(row, 2) = static_cast<float>(vals[c.z]);
  if (!d->positions.row(row).allFinite())
    body.fail(record, "non-finite coordinate at vertex " + std::to_string(r));
  if (c.color) {
    for (int k = 0; k < 3; ++k) {
      const int pi = k == 0 ? c.red : k == 1 ? c.green : c.blue;
      const double v0 = vals[pi];
      const float v = static_cast<float>(ply_is_float(c.element->props[pi].type) ? v0 : v0 / 255.0);
      if (!std::isfinite(v)) body.fail(record, "non-finite colour at vertex " + std::to_string(r));
      d->colors(row, k) = v;
    }
  }
  if (c.thickness >= 0) {
    d->thickness[row] = static_cast<float>(vals[c.thickness]);
    if (!std::isfinite(d->thickness[row]))
      body.fail(record, "non-finite thickness at vertex " + std::to_string(r));
  }
}

// Edge r, which must join two consecutive vertices of the P and repeat no earlier edge; marked
// in edge_seen at its lower vertex.
void check_edge(const std::vector<double>& vals, int iv1, int iv2, std::uint64_t r, std::size_t P,
                PlyBody& body, const PlyBody::Mark& record, std::vector<bool>* edge_seen) {
  const std::int64_t a = whole(vals[iv1]), b = whole(vals[iv2]);
  if (a < 0 || b < 0 || static_cast<std::uint64_t>(a) >= P || static_cast<std::uint64_t>(b) >= P)
    body.fail(record, "edge " + std::to_string(r) + " refers to a vertex out of range (" +
                          std::to_string(P) + " vertices)");
  const std::int64_t lo = std::min(a, b), hi = std::max(a, b);
  if (hi != lo + 1)
    body.fail(record, "edge " + std::to_string(r) + " joins vertices " + std::to_string(a) +
                          " and " + std::to_string(b) + ", which are not consecutive");
  if ((*edge_seen)[static_cast<std::size_t>(lo)])
    body.fail(record, "edge " + std::to_string(r) + " repeats an earlier edge");
  (*edge_seen)[static_cast<std::size_t>(lo)] = true;
}

// What the body holds besides the vertices: the first strand element's segment counts and the
// first edge element's edges, each with where it starts for messages about it as a whole.
struct StrandRecords {
  std::vector<std::uint32_t> segments;
  bool have_strands = false, have_edges = false;
  std::vector<bool> edge_seen;
  PlyBody::Mark strand_mark{0, 0}, edge_mark{0, 0};
};

// Every element of the body, in order: vertices into d, the first strand and edge elements into
// the records, anything else read past.
StrandRecords read_body(const PlyHeader& header, const VertexColumns& c, PlyBody& body,
                        const std::filesystem::path& name, StrandSetData* d) {
  const auto P = static_cast<std::size_t>(c.element->count);
  StrandRecords rec;
  std::vector<double> vals;
  for (const PlyElement& e : header.elements) {
    const bool is_vertex = &e == c.element, is_strand = e.name == "strand" && !rec.have_strands,
               is_edge = e.name == "edge" && !rec.have_edges;
    int iseg = -1, iv1 = -1, iv2 = -1;
    if (is_strand) {
      iseg = e.find("nsegs");
      for (std::size_t i = 0; iseg < 0 && i < e.props.size(); ++i)
        if (!e.props[i].list) iseg = static_cast<int>(i);
      if (iseg < 0) throw FileError::at_line(name, e.line, "strand element has no segment count");
      rec.have_strands = true;
      rec.strand_mark = body.mark();
      rec.segments.reserve(static_cast<std::size_t>(e.count));
    }
    if (is_edge) {
      iv1 = e.find("vertex1");
      iv2 = e.find("vertex2");
      if (iv1 < 0 || iv2 < 0)
        throw FileError::at_line(name, e.line, "edge element lacks vertex1 or vertex2");
      rec.have_edges = true;
      rec.edge_mark = body.mark();
      rec.edge_seen.assign(P, false);
    }
    vals.assign(e.props.size(), 0.0);
    for (std::uint64_t r = 0; r < e.count; ++r) {
      const PlyBody::Mark record = body.mark();
      for (std::size_t i = 0; i < e.props.size(); ++i) {
        const PlyProperty& p = e.props[i];
        if (!p.list) {
          vals[i] = body.value(p);
          continue;
        }
        body.skip(p);
      }
      if (is_vertex) {
        store_vertex(c, vals, r, body, record, d);
      } else if (is_strand) {
        const std::int64_t n = whole(vals[iseg]);
        if (n < 0 || n >= std::int64_t{1} << 32)
          body.fail(record, "strand " + std::to_string(r) + " has an invalid segment count");
        rec.segments.push_back(static_cast<std::uint32_t>(n));
      } else if (is_edge) {
        check_edge(vals, iv1, iv2, r, P, body, record, &rec.edge_seen);
      }
    }
  }
  if (!body.at_end()) body.fail("unexpected data after the last element");
  return rec;
}

// The strand offsets: from the segment counts, which must cover the P vertices exactly, or
// without a strand element strands of kPlyPointsPerStrand points.
void strand_offsets(const StrandRecords& rec, const VertexColumns& c, PlyBody& body,
                    const std::filesystem::path& name, StrandSetData* d) {
  const auto P = static_cast<std::size_t>(c.element->count);
  d->offsets.push_back(0);
  if (rec.have_strands) {
    std::uint64_t total = 0;
    for (std::uint32_t s : rec.segments) {
      total += std::uint64_t{s} + 1;
      if (total > P) break;
      d->offsets.push_back(static_cast<std::uint32_t>(total));
    }
    if (total != P)
      body.fail(rec.strand_mark,
                "strand segment counts describe " +
                    (total > P ? "more than " + std::to_string(P) : std::to_string(total)) +
                    " vertices, the file has " + std::to_string(P));
  } else {
    if (P % kPlyPointsPerStrand != 0)
      throw FileError::at_line(name, c.element->line,
                               "no strand element and the vertex count " + std::to_string(P) +
                                   " is not a multiple of " + std::to_string(kPlyPointsPerStrand));
    for (std::size_t s = 1; s <= P / kPlyPointsPerStrand; ++s)
      d->offsets.push_back(static_cast<std::uint32_t>(s * kPlyPointsPerStrand));
  }
}

// With an edge element, the edges must join exactly the consecutive points of each strand.
void check_edges_follow_strands(const StrandRecords& rec, std::size_t P, PlyBody& body,
                                const StrandSetData& d) {
  if (!rec.have_edges) return;
  std::size_t s = 0;
  for (std::size_t v = 0; v + 1 < P; ++v) {
    while (d.offsets[s + 1] <= v) ++s;
    const bool inside = v + 1 < d.offsets[s + 1];
    if (inside && !rec.edge_seen[v])
      body.fail(rec.edge_mark, "no edge joins vertices " + std::to_string(v) + " and " +
                                   std::to_string(v + 1) + " of strand " + std::to_string(s));
    if (!inside && rec.edge_seen[v])
      body.fail(rec.edge_mark, "an edge joins vertex " + std::to_string(v) + " of strand " +
                                   std::to_string(s) + " to the next strand");
  }
}

}  // namespace

StrandSetData parse_strand_ply(std::span<const std::uint8_t> bytes,
                               const std::filesystem::path& name) {
  const PlyHeader header = read_ply_header(bytes, name);
  const VertexColumns columns = vertex_columns(header, name);
  const auto P = static_cast<std::size_t>(columns.element->count);
  StrandSetData d;
  d.positions.resize(static_cast<Eigen::Index>(P), 3);
  if (columns.color) d.colors.resize(static_cast<Eigen::Index>(P), 3);
  if (columns.thickness >= 0) d.thickness.resize(static_cast<Eigen::Index>(P));
  PlyBody body(bytes, header, name);
  const StrandRecords records = read_body(header, columns, body, name, &d);
  strand_offsets(records, columns, body, name, &d);
  check_edges_follow_strands(records, P, body, d);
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
