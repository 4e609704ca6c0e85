#include "core/io/mesh_soup.hpp"

#include "core/io/file_error.hpp"
#include "core/scene/mesh.hpp"

#include <algorithm>
#include <string>
#include <unordered_map>

namespace ss {

void add_polygon(MeshSoup& soup, const std::vector<std::uint32_t>& ids, std::size_t face) {
  for (std::size_t a = 0; a < ids.size(); ++a)
    for (std::size_t b = a + 1; b < ids.size(); ++b)
      if (ids[a] == ids[b]) return;
  for (std::size_t k = 1; k + 1 < ids.size(); ++k) {
    soup.triangles.push_back({ids[0], ids[k], ids[k + 1]});
    soup.triangle_source.push_back(face);
  }
}

namespace {

using Triangle = std::array<std::uint32_t, 3>;

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
}

// True when triangle t runs from a to b (the edge in that direction).
bool runs(const Triangle& t, std::uint32_t a, std::uint32_t b) {
  for (int k = 0; k < 3; ++k)
    if (t[k] == a && t[(k + 1) % 3] == b) return true;
  return false;
}

// Flips triangles so that every manifold edge is crossed in opposite directions by its two
// faces (breadth first from the first face of each piece, then whichever orientation most of
// the piece's faces had). Edges with more than two faces are
// left alone: the mesh is refused for them afterwards.
void orient_consistently(std::vector<Triangle>& triangles) {
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> faces_of;
  faces_of.reserve(triangles.size() * 2);
  for (std::uint32_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      faces_of[edge_key(triangles[t][k], triangles[t][(k + 1) % 3])].push_back(t);
  std::vector<std::uint8_t> seen(triangles.size(), 0);
  std::vector<std::uint32_t> queue;
  for (std::uint32_t seed = 0; seed < triangles.size(); ++seed) {
    if (seen[seed]) continue;
    seen[seed] = 1;
    queue.assign(1, seed);
    std::size_t flipped = 0;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const Triangle& t = triangles[queue[q]];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = t[k], b = t[(k + 1) % 3];
        const auto& faces = faces_of[edge_key(a, b)];
        if (faces.size() != 2) continue;
        const std::uint32_t other = faces[0] == queue[q] ? faces[1] : faces[0];
        if (seen[other]) continue;
        seen[other] = 1;
        if (runs(triangles[other], a, b)) {
          std::swap(triangles[other][1], triangles[other][2]);
          ++flipped;
        }
        queue.push_back(other);
      }
    }
    // The seed may be the odd face out: keep the orientation most of the piece had.
    if (2 * flipped > queue.size())
      for (std::uint32_t t : queue) std::swap(triangles[t][1], triangles[t][2]);
  }
}

}  // namespace

MeshData mesh_from_soup(const MeshSoup& soup_in, const std::filesystem::path& path) {
  MeshSoup soup = soup_in;
  orient_consistently(soup.triangles);
  MeshData data;
  TriMesh& mesh = data.mesh;
  const std::size_t nv = soup.vertex_count();
  mesh.reserve(nv, nv + soup.triangles.size() + 16, soup.triangles.size());
  std::vector<TriMesh::VertexHandle> handles(nv);
  for (std::size_t v = 0; v < nv; ++v)
    handles[v] =
        mesh.add_vertex(TriMesh::Point(soup.xyz[3 * v], soup.xyz[3 * v + 1], soup.xyz[3 * v + 2]));
  const QuietOpenMesh quiet;  // a rejected face is reported below, in the studio's words
  for (std::size_t t = 0; t < soup.triangles.size(); ++t) {
    const auto& tri = soup.triangles[t];
    if (!mesh.add_face(handles[tri[0]], handles[tri[1]], handles[tri[2]]).is_valid())
      throw FileError(path, "face " + std::to_string(soup.triangle_source[t]) +
                                " makes the mesh non-manifold (an edge with more than two faces, "
                                "or a vertex where separate sheets of faces meet)");
  }
  const bool all_labelled =
      nv > 0 && soup.labels.size() == nv &&
      std::all_of(soup.labels.begin(), soup.labels.end(), [](long long l) { return l >= 0; });
  if (all_labelled) {
    data.labels.resize(nv);
    for (std::size_t v = 0; v < nv; ++v) data.labels[v] = static_cast<std::uint8_t>(soup.labels[v]);
  }
  data.source_path = path.string();
  data.update_normals();
  return data;
}

}  // namespace ss
