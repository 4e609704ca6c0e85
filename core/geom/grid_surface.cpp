#include "core/geom/grid_surface.hpp"

#include "core/geom/distance_transform.hpp"
#include "core/geom/iso_surface.hpp"

#include <cmath>
#include <stdexcept>

namespace ss::geom {

void signed_distance_from_inside(const std::vector<std::uint8_t>& inside, ScalarGrid* grid) {
  if (inside.size() != grid->node_count())
    throw std::invalid_argument("signed_distance_from_inside: flags do not match the grid");
  std::vector<std::uint8_t> outside(inside.size());
  for (std::size_t i = 0; i < inside.size(); ++i) outside[i] = !inside[i];
  const std::vector<float> to_in = squared_distance_transform(inside, grid->nx, grid->ny, grid->nz);
  const std::vector<float> to_out =
      squared_distance_transform(outside, grid->nx, grid->ny, grid->nz);
  const float big = grid->spacing * static_cast<float>(grid->nx + grid->ny + grid->nz);
  for (std::size_t i = 0; i < inside.size(); ++i) {
    const float d = inside[i] ? -(std::sqrt(to_out[i]) - 0.5f) : std::sqrt(to_in[i]) - 0.5f;
    grid->values[i] = std::isfinite(d) ? d * grid->spacing : (inside[i] ? -big : big);
  }
}

MeshData closed_surface_of_field(const ScalarGrid& field) {
  ScalarGrid padded;
  padded.allocate(field.origin, field.spacing, field.nx, field.ny, field.nz);
  for (std::size_t i = 0; i < field.node_count(); ++i)
    padded.values[i] = field.values[i] == 0 ? 1e-6f : field.values[i];
  for (int k = 0; k < field.nz; ++k)
    for (int j = 0; j < field.ny; ++j)
      for (int i = 0; i < field.nx; ++i)
        if (i == 0 || j == 0 || k == 0 || i == field.nx - 1 || j == field.ny - 1 ||
            k == field.nz - 1)
          padded.values[field.index(i, j, k)] = field.spacing;
  const IsoSurface iso = extract_iso_surface(padded);
  MeshData m;
  std::vector<TriMesh::VertexHandle> handles;
  handles.reserve(iso.points.size());
  for (const Eigen::Vector3f& p : iso.points)
    handles.push_back(m.mesh.add_vertex({p.x(), p.y(), p.z()}));
  for (const auto& t : iso.triangles) m.mesh.add_face(handles[t[0]], handles[t[1]], handles[t[2]]);
  m.update_normals();
  return m;
}

}  // namespace ss::geom
