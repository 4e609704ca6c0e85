#include <gtest/gtest.h>

#include "render/picking.hpp"

namespace ss {
namespace {

TEST(Picking, RayTriangleHitsAndMisses) {
  const Eigen::Vector3f a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  const Ray hit{{0.25f, 0.25f, 1.f}, {0, 0, -1}};
  ASSERT_TRUE(intersect_triangle(hit, a, b, c));
  EXPECT_NEAR(*intersect_triangle(hit, a, b, c), 1.f, 1e-6f);
  EXPECT_FALSE(intersect_triangle({{0.8f, 0.8f, 1.f}, {0, 0, -1}}, a, b, c));
  EXPECT_FALSE(intersect_triangle({{0.25f, 0.25f, 1.f}, {0, 0, 1}}, a, b, c));  // behind
  EXPECT_FALSE(intersect_triangle({{0.25f, 0.25f, 1.f}, {1, 0, 0}}, a, b, c));  // parallel
}

TEST(Picking, PicksNearestMeshAndStrands) {
  Scene scene;
  auto quad = [](float z) {
    auto m = std::make_shared<MeshData>();
    auto v0 = m->mesh.add_vertex({-1, -1, z}), v1 = m->mesh.add_vertex({1, -1, z});
    auto v2 = m->mesh.add_vertex({1, 1, z}), v3 = m->mesh.add_vertex({-1, 1, z});
    m->mesh.add_face(v0, v1, v2);
    m->mesh.add_face(v0, v2, v3);
    return m;
  };
  const NodeId far = scene.add("far", quad(-0.5f));
  const NodeId near = scene.add("near", quad(0.f));
  OrbitCamera orbit;
  orbit.distance = 3.f;
  const ViewCamera v = orbit.view(200, 200);
  auto hit = pick(scene, v, 100.f, 100.f);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->node, near);
  EXPECT_NEAR(hit->position.z(), 0.f, 1e-4f);
  scene.set_visible(near, false);
  hit = pick(scene, v, 100.f, 100.f);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->node, far);
  // A strand point in front of the quads wins within the pixel radius.
  auto strands = std::make_shared<StrandSetData>(StrandSetData::uniform(1, 2));
  strands->positions << 0.f, 0.f, 1.f, 0.f, 0.1f, 1.f;
  const NodeId hair = scene.add("hair", strands);
  hit = pick(scene, v, 100.f, 100.f);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->node, hair);
  EXPECT_FALSE(pick(scene, v, 2.f, 2.f));
}

}  // namespace
}  // namespace ss
