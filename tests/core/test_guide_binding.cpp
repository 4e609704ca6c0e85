// Tests of binding guide roots to meshes: the mesh most roots lie on is chosen among several,
// roots beyond the tolerance stay unbound, and the weights give back the root.
#include "core/groom/guide_binding.hpp"

#include <gtest/gtest.h>

namespace ss::groom {
namespace {

std::shared_ptr<const MeshData> square(float y) {
  auto m = std::make_shared<MeshData>();
  const auto a = m->mesh.add_vertex({-1, y, -1}), b = m->mesh.add_vertex({1, y, -1}),
             c = m->mesh.add_vertex({1, y, 1}), d = m->mesh.add_vertex({-1, y, 1});
  m->mesh.add_face(a, c, b);
  m->mesh.add_face(a, d, c);
  m->update_normals();
  return m;
}

TEST(GuideBinding, ChoosesTheMeshUnderMostRoots) {
  const StrandSetData curves =
      StrandSetData::from_polylines({{{0.2f, 0.001f, 0.3f}, {0.2f, -0.1f, 0.3f}},
                                     {{-0.5f, 0.f, 0.5f}, {-0.5f, -0.1f, 0.5f}},
                                     {{0.f, 0.5f, 0.f}, {0.f, 0.4f, 0.f}}});
  Eigen::Matrix4f lifted = Eigen::Matrix4f::Identity();
  lifted(1, 3) = 0.5f;  // the second square sits at y = 0.5 (one root on it)
  const GuideBinding b = bind_guides(
      curves, {{square(0), Eigen::Matrix4f::Identity(), 7}, {square(0), lifted, 8}}, 0.01f);
  EXPECT_EQ(b.mesh, 0);
  EXPECT_EQ(b.guides.mesh, 7u);
  EXPECT_EQ(b.unbound, 1u);
  EXPECT_EQ(b.guides.root_faces[2], -1);
  ASSERT_GE(b.guides.root_faces[0], 0);
  const auto mesh = square(0);
  const MeshData& m = *mesh;
  const auto f = TriMesh::FaceHandle(b.guides.root_faces[0]);
  Eigen::Vector3f p = Eigen::Vector3f::Zero();
  int k = 0;
  for (const auto v : m.mesh.fv_range(f)) {
    const auto& q = m.mesh.point(v);
    p += b.guides.root_barycentric(0, k++) * Eigen::Vector3f(q[0], q[1], q[2]);
  }
  EXPECT_NEAR((p - Eigen::Vector3f(0.2f, 0, 0.3f)).norm(), 0, 1e-5f);
  EXPECT_EQ(b.guides.guide_colors.rows(), 3);
}

TEST(GuideBinding, NoMeshNearLeavesAllUnbound) {
  const StrandSetData curves = StrandSetData::from_polylines({{{0, 5, 0}, {0, 4, 0}}});
  const GuideBinding b = bind_guides(curves, {{square(0), Eigen::Matrix4f::Identity(), 7}}, 0.01f);
  EXPECT_EQ(b.mesh, -1);
  EXPECT_EQ(b.guides.mesh, 0u);
  EXPECT_EQ(b.unbound, 1u);
  EXPECT_THROW(bind_guides(curves, {}, 0.01f), std::invalid_argument);
}

}  // namespace
}  // namespace ss::groom
