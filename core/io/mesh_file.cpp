#include "core/io/mesh_file.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/file_formats.hpp"
#include "core/io/gltf_import.hpp"
#include "core/io/mesh_soup.hpp"
#include "core/io/ply_reader.hpp"
#include "core/io/stl_mesh.hpp"
#include "core/io/text_words.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ss {

namespace {

namespace fs = std::filesystem;

// A value read from a file as the shortest text that reads back to it: a whole number without
// a fraction ("-2147483648", not "-2147483648.000000").
std::string value_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

bool parse_i64(std::string_view s, long long* v) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// ---- PLY ----

MeshData read_ply(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  const PlyHeader header = read_ply_header(bytes, path);
  const std::vector<PlyElement>& elements = header.elements;

  MeshSoup soup;
  PlyBody in(bytes, header, path);
  bool have_vertices = false;
  std::uint64_t vertex_count = 0;
  std::vector<std::uint32_t> ids;
  std::size_t face_number = 0;
  for (const PlyElement& e : elements) {
    if (e.name == "vertex") {
      int ix = -1, iy = -1, iz = -1, il = -1;
      for (std::size_t i = 0; i < e.props.size(); ++i) {
        const PlyProperty& p = e.props[i];
        if (p.list) continue;
        if (p.name == "x") ix = static_cast<int>(i);
        if (p.name == "y") iy = static_cast<int>(i);
        if (p.name == "z") iz = static_cast<int>(i);
        if (p.name == "label" && p.type != PlyType::F32 && p.type != PlyType::F64)
          il = static_cast<int>(i);
      }
      if (ix < 0 || iy < 0 || iz < 0) throw FileError(path, "vertex element without x, y and z");
      have_vertices = true;
      vertex_count = e.count;
      soup.xyz.resize(3 * e.count);
      soup.labels.assign(e.count, il >= 0 ? 0 : -1);
      for (std::uint64_t v = 0; v < e.count; ++v)
        for (std::size_t i = 0; i < e.props.size(); ++i) {
          const PlyProperty& p = e.props[i];
          if (p.list) {
            in.skip(p);
            continue;
          }
          const double x = in.value(p);
          const int at = static_cast<int>(i);
          if (at == ix || at == iy || at == iz) {
            if (!std::isfinite(x) || std::abs(x) > 3.0e38)
              in.fail("vertex " + std::to_string(v) + " has a non-finite coordinate");
            soup.xyz[3 * v + (at == ix ? 0 : at == iy ? 1 : 2)] = static_cast<float>(x);
          } else if (at == il) {
            if (x < 0 || x > 255 || x != std::floor(x))
              in.fail("vertex " + std::to_string(v) + " has label " + std::to_string(x) +
                      " outside [0, 255]");
            soup.labels[v] = static_cast<long long>(x);
          }
        }
    } else if (e.name == "face") {
      int il = -1;
      for (std::size_t i = 0; i < e.props.size(); ++i)
        if (e.props[i].list &&
            (e.props[i].name == "vertex_indices" || e.props[i].name == "vertex_index"))
          il = static_cast<int>(i);
      if (il < 0) throw FileError(path, "face element without a vertex_indices list");
      if (!have_vertices) throw FileError(path, "face element before the vertex element");
      for (std::uint64_t f = 0; f < e.count; ++f, ++face_number)
        for (std::size_t i = 0; i < e.props.size(); ++i) {
          const PlyProperty& p = e.props[i];
          if (static_cast<int>(i) != il) {
            in.skip(p);
            continue;
          }
          const PlyBody::Mark list_at = in.mark();  // the list's length, on the face's own line
          const std::size_t count = in.list_length(p);
          if (count < 3)
            in.fail(list_at, "face " + std::to_string(f) + " has fewer than 3 vertices");
          ids.resize(count);
          for (std::size_t k = 0; k < count; ++k) {
            const PlyBody::Mark at = in.mark();  // the index's own place, for messages
            const double id = in.value(p);
            if (id != std::floor(id))
              in.fail(at, "face " + std::to_string(f) + " has a vertex index " + value_text(id) +
                              " that is not a whole number");
            if (id < 0 || id >= static_cast<double>(vertex_count))
              in.fail(at, "face " + std::to_string(f) + " refers to vertex " + value_text(id) +
                              " of " + std::to_string(vertex_count));
            ids[k] = static_cast<std::uint32_t>(id);
          }
          add_polygon(soup, ids, f);
        }
    } else {
      for (std::uint64_t r = 0; r < e.count; ++r)
        for (const PlyProperty& p : e.props) in.skip(p);
    }
  }
  if (!have_vertices) throw FileError(path, "no vertex element");
  return mesh_from_soup(soup, path);
}

// ---- OBJ ----

MeshData read_obj(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  MeshSoup soup;
  std::vector<std::uint32_t> ids;
  const std::string_view all(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  std::size_t pos = 0, line = 0, face = 0;
  while (pos < all.size()) {
    const TextLine l = text_line(all, pos);
    const std::string_view text = all.substr(pos, l.end - pos);
    pos = l.next;
    ++line;
    const auto w = split_words(text);
    if (w.empty() || w[0][0] == '#') continue;
    if (w[0] == "v") {
      if (w.size() < 4)
        throw FileError::at_line(path, line, "vertex with fewer than 3 coordinates");
      for (int d = 0; d < 3; ++d) {
        double x = 0;
        const std::string_view word = w[1 + d];
        const auto r = std::from_chars(word.data(), word.data() + word.size(), x);
        if (r.ec != std::errc() || r.ptr != word.data() + word.size())
          throw FileError::at_line(
              path, line,
              "vertex coordinate " + number_problem(word, r.ptr == word.data() + word.size()
                                                              ? r.ec
                                                              : std::errc::invalid_argument));
        if (!std::isfinite(x) || std::abs(x) > 3.0e38)
          throw FileError::at_line(path, line,
                                   "vertex coordinate " + quote_token(word) +
                                       " is out of range (a float holds up to 3.4e38)");
        soup.xyz.push_back(static_cast<float>(x));
      }
      soup.labels.push_back(-1);
    } else if (w[0] == "f") {
      if (w.size() < 4) throw FileError::at_line(path, line, "face with fewer than 3 vertices");
      const long long nv = static_cast<long long>(soup.xyz.size() / 3);
      ids.clear();
      for (std::size_t k = 1; k < w.size(); ++k) {
        const std::string_view ref = w[k].substr(0, w[k].find('/'));
        long long id = 0;
        if (!parse_i64(ref, &id) || id == 0)
          throw FileError::at_line(path, line, "bad face vertex " + quote_token(w[k]));
        const long long index = id > 0 ? id - 1 : nv + id;
        if (index < 0 || index >= nv)
          throw FileError::at_line(path, line,
                                   "face vertex " + std::to_string(id) + " out of range (" +
                                       std::to_string(nv) + " vertices so far)");
        ids.push_back(static_cast<std::uint32_t>(index));
      }
      add_polygon(soup, ids, face++);
    }
  }
  return mesh_from_soup(soup, path);
}

}  // namespace

bool is_mesh_file(const fs::path& path) {
  const FileFormat* format = find_file_format(path);
  return format && format->reads_mesh;
}

bool is_mesh_write_file(const fs::path& path) {
  const FileFormat* format = find_file_format(path);
  return format && format->writes_mesh;
}

MeshData read_mesh_file(const fs::path& path) {
  if (!is_mesh_file(path))
    throw FileError(path,
                    "unknown mesh file extension " + quote_token(lower_extension(path)) + " (" +
                        extension_list([](const FileFormat& f) { return f.reads_mesh; }) + ")");
  const std::string ext = lower_extension(path);
  if (ext == ".gltf" || ext == ".glb") return mesh_from_soup(read_gltf_triangles(path), path);
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  if (ext == ".stl") return mesh_from_soup(parse_stl(bytes, path), path);
  return ext == ".ply" ? read_ply(path, bytes) : read_obj(path, bytes);
}

void write_mesh_file(const fs::path& path, const MeshData& data) {
  if (!is_mesh_write_file(path))
    throw FileError(path, "cannot write meshes as " + quote_token(lower_extension(path)) + " (" +
                              extension_list([](const FileFormat& f) { return f.writes_mesh; }) +
                              ")");
  const std::string ext = lower_extension(path);
  const TriMesh& mesh = data.mesh;
  for (const auto vh : mesh.vertices()) {
    const auto& q = mesh.point(vh);
    if (!std::isfinite(q[0]) || !std::isfinite(q[1]) || !std::isfinite(q[2]))
      throw FileError(path, "vertex " + std::to_string(vh.idx()) + " is not finite");
  }
  const bool labels = data.has_labels();
  if (ext == ".obj") {
    std::string text = "# Strand Studio mesh, metres\n";
    char buf[128];
    for (const auto vh : mesh.vertices()) {
      const auto& q = mesh.point(vh);
      std::snprintf(buf, sizeof(buf), "v %.9g %.9g %.9g\n", q[0], q[1], q[2]);
      text += buf;
    }
    for (const auto fh : mesh.faces()) {
      text += "f";
      for (const auto vh : mesh.fv_range(fh)) {
        text += ' ';
        text += std::to_string(vh.idx() + 1);
      }
      text += "\n";
    }
    write_file_atomic(path, text);
    return;
  }
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment Strand Studio mesh, metres\n";
  header += "element vertex " + std::to_string(mesh.n_vertices()) +
            "\nproperty float x\nproperty float y\nproperty float z\n";
  if (labels) header += "property uchar label\n";
  header += "element face " + std::to_string(mesh.n_faces()) +
            "\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<std::uint8_t> out(header.begin(), header.end());
  out.reserve(out.size() + mesh.n_vertices() * 13 + mesh.n_faces() * 13);
  const auto put = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    out.insert(out.end(), b, b + n);
  };
  for (const auto vh : mesh.vertices()) {
    const auto& q = mesh.point(vh);
    const float xyz[3] = {q[0], q[1], q[2]};
    put(xyz, sizeof(xyz));
    if (labels) out.push_back(data.labels[static_cast<std::size_t>(vh.idx())]);
  }
  for (const auto fh : mesh.faces()) {
    std::int32_t ids[3] = {0, 0, 0};
    int a = 0;
    for (const auto vh : mesh.fv_range(fh))
      if (a < 3) ids[a++] = vh.idx();
    out.push_back(3);
    put(ids, sizeof(ids));
  }
  write_file_atomic(path, std::span<const std::uint8_t>(out));
}

}  // namespace ss
