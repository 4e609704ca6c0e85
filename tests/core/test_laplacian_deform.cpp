// Laplacian deformation: targets on every vertex are met, a shifted handle drags a smooth
// neighbourhood and leaves the far side, bad targets are rejected.
#include "core/geom/laplacian_deform.hpp"

#include "core/synthetic/head_mesh.hpp"

#include <gtest/gtest.h>

namespace ss::geom {
namespace {

MeshData small_head() {
  synthetic::HeadParams params;
  params.resolution = 20;
  return synthetic::make_head_bust(params);
}

Eigen::Vector3f point_of(const TriMesh& m, int v) {
  const auto& p = m.point(TriMesh::VertexHandle(v));
  return {p[0], p[1], p[2]};
}

TEST(LaplacianDeform, TranslatedTargetsTranslateTheMeshExactly) {
  const MeshData head = small_head();
  const Eigen::Vector3f shift(0.01f, -0.02f, 0.005f);
  std::vector<DeformTarget> targets;
  for (int v = 0; v < static_cast<int>(head.mesh.n_vertices()); v += 5)
    targets.push_back({v, point_of(head.mesh, v) + shift, 1.0f});
  const std::vector<Eigen::Vector3f> moved = laplacian_deform(head.mesh, targets);
  double worst = 0;
  for (int v = 0; v < static_cast<int>(moved.size()); ++v)
    worst =
        std::max(worst, static_cast<double>((moved[v] - point_of(head.mesh, v) - shift).norm()));
  EXPECT_LT(worst, 1e-5);  // translations keep every Laplacian coordinate
}

TEST(LaplacianDeform, AHandleDragsItsNeighbourhoodSmoothly) {
  const MeshData head = small_head();
  const int n = static_cast<int>(head.mesh.n_vertices());
  // The highest vertex is lifted by 1 cm; the lowest tenth of the mesh is held.
  int top = 0;
  for (int v = 0; v < n; ++v)
    if (point_of(head.mesh, v).y() > point_of(head.mesh, top).y()) top = v;
  std::vector<DeformTarget> targets = {
      {top, point_of(head.mesh, top) + Eigen::Vector3f(0, 0.01f, 0), 100.0f}};
  for (int v = 0; v < n; ++v)
    if (point_of(head.mesh, v).y() < -0.35f) targets.push_back({v, point_of(head.mesh, v), 100.0f});
  const std::vector<Eigen::Vector3f> moved = laplacian_deform(head.mesh, targets, 1.0);
  EXPECT_NEAR(moved[top].y() - point_of(head.mesh, top).y(), 0.01f, 1e-3f);
  // A neighbour follows part of the way; the held bottom stays.
  const int neighbour = head.mesh.cvv_begin(TriMesh::VertexHandle(top))->idx();
  const float follow = moved[neighbour].y() - point_of(head.mesh, neighbour).y();
  EXPECT_GT(follow, 0.003f);
  EXPECT_LT(follow, 0.0105f);
  for (const DeformTarget& t : targets) {
    if (t.vertex == top) continue;
    EXPECT_LT((moved[t.vertex] - t.position).norm(), 1e-4f);
  }
}

TEST(LaplacianDeform, BadTargetsAreRejected) {
  const MeshData head = small_head();
  EXPECT_THROW(laplacian_deform(head.mesh, {{-1, Eigen::Vector3f::Zero(), 1}}),
               std::invalid_argument);
  EXPECT_THROW(laplacian_deform(head.mesh, {{0, Eigen::Vector3f::Constant(NAN), 1}}),
               std::invalid_argument);
  EXPECT_THROW(laplacian_deform(head.mesh, {{0, Eigen::Vector3f::Zero(), 0}}),
               std::invalid_argument);
  EXPECT_THROW(laplacian_deform(head.mesh, {}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace ss::geom
