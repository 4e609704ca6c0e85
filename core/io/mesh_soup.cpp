#include "core/io/mesh_soup.hpp"

#include "core/io/file_error.hpp"

#include <algorithm>
#include <string>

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

MeshData mesh_from_soup(const MeshSoup& soup, const std::filesystem::path& path) {
  MeshData data;
  TriMesh& mesh = data.mesh;
  const std::size_t nv = soup.vertex_count();
  mesh.reserve(nv, nv + soup.triangles.size() + 16, soup.triangles.size());
  std::vector<TriMesh::VertexHandle> handles(nv);
  for (std::size_t v = 0; v < nv; ++v)
    handles[v] =
        mesh.add_vertex(TriMesh::Point(soup.xyz[3 * v], soup.xyz[3 * v + 1], soup.xyz[3 * v + 2]));
  for (std::size_t t = 0; t < soup.triangles.size(); ++t) {
    const auto& tri = soup.triangles[t];
    if (!mesh.add_face(handles[tri[0]], handles[tri[1]], handles[tri[2]]).is_valid())
      throw FileError(path, "face " + std::to_string(soup.triangle_source[t]) +
                                " makes the mesh non-manifold (an edge with more than two faces, "
                                "or faces of opposite orientation)");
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
