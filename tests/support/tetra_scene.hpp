#pragma once
// A small scene for format tests: a unit tetrahedron "Tetra" (outward faces) and two strands
// "Hair" with grey colours, moved 1 m up.
#include "core/scene/scene.hpp"

#include <memory>

namespace ss::test {

inline Scene tetra_and_hair_scene() {
  Scene scene;
  auto mesh = std::make_shared<MeshData>();
  TriMesh::VertexHandle v[4] = {mesh->mesh.add_vertex({0, 0, 0}), mesh->mesh.add_vertex({1, 0, 0}),
                                mesh->mesh.add_vertex({0, 1, 0}), mesh->mesh.add_vertex({0, 0, 1})};
  mesh->mesh.add_face(v[0], v[2], v[1]);
  mesh->mesh.add_face(v[0], v[1], v[3]);
  mesh->mesh.add_face(v[0], v[3], v[2]);
  mesh->mesh.add_face(v[1], v[2], v[3]);
  mesh->update_normals();
  scene.add("Tetra", std::shared_ptr<const MeshData>(mesh));
  auto strands = std::make_shared<StrandSetData>(StrandSetData::from_polylines(
      {{{0, 0, 0}, {0, -0.1f, 0}, {0, -0.2f, 0.01f}}, {{0.1f, 0, 0}, {0.1f, -0.1f, 0}}}));
  strands->colors = PointMatrix::Constant(5, 3, 0.5f);
  Transform moved;
  moved.translation = Eigen::Vector3f(0, 1, 0);
  scene.add("Hair", std::shared_ptr<const StrandSetData>(strands), 0, moved);
  return scene;
}

}  // namespace ss::test
