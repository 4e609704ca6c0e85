// Distances from a reconstructed surface to the true one, against planes whose answer is known.
#include "core/scan/surface_error.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace ss::scan {
namespace {

// An n x n grid over [-0.1, 0.1]^2 at height z, labelled Hair where x > 0 when labelled.
MeshData plane(int n, float z, bool labelled) {
  MeshData d;
  std::vector<TriMesh::VertexHandle> v;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float x = -0.1f + 0.2f * i / (n - 1), y = -0.1f + 0.2f * j / (n - 1);
      v.push_back(d.mesh.add_vertex({x, y, z}));
      if (labelled)
        d.labels.push_back(
            static_cast<std::uint8_t>(x > 0 ? RegionLabel::Hair : RegionLabel::Body));
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      d.mesh.add_face(v[a], v[a + 1], v[a + n + 1]);
      d.mesh.add_face(v[a], v[a + n + 1], v[a + n]);
    }
  d.update_normals();
  return d;
}

TEST(SurfaceError, OffsetPlaneIsItsOffsetEverywhere) {
  const MeshData truth = plane(41, 0.f, true);
  const MeshData result = plane(21, 0.01f, false);
  const SurfaceError e = surface_error(result, Eigen::Isometry3d::Identity(), truth, true);
  EXPECT_NEAR(e.all.mean_m, 0.01, 1e-6);
  EXPECT_NEAR(e.all.p95_m, 0.01, 1e-6);
  EXPECT_NEAR(e.all.area_m2, 0.04, 1e-6);
  // The hair half (x > 0 in the truth) is about half the area.
  EXPECT_NEAR(e.hair.area_m2, 0.02, 0.003);
  EXPECT_NEAR(e.hair.mean_m, 0.01, 1e-6);
}

TEST(SurfaceError, TransformIsAppliedAndThePercentileIsAreaWeighted) {
  const MeshData truth = plane(41, 0.f, false);
  MeshData result = plane(21, 0.f, false);
  // Lift one corner vertex by 5 cm: it stands for a tiny share of the area, so the p95 stays put.
  result.mesh.set_point(TriMesh::VertexHandle(0), {-0.1f, -0.1f, 0.05f});
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0, 0, 0.02);
  const SurfaceError e = surface_error(result, T, truth);
  EXPECT_NEAR(e.all.p95_m, 0.02, 1e-6);
  EXPECT_GT(e.all.mean_m, 0.02);
  EXPECT_LT(e.all.mean_m, 0.0205);
  EXPECT_EQ(e.hair.area_m2, 0.0);  // no labels, no hair
}

TEST(SurfaceError, RejectsEmptyMeshesAndMissingLabels) {
  const MeshData truth = plane(5, 0.f, false);
  EXPECT_THROW(surface_error(MeshData{}, Eigen::Isometry3d::Identity(), truth),
               std::invalid_argument);
  EXPECT_THROW(surface_error(truth, Eigen::Isometry3d::Identity(), MeshData{}),
               std::invalid_argument);
  EXPECT_THROW(surface_error(truth, Eigen::Isometry3d::Identity(), truth, true),
               std::invalid_argument);
}

}  // namespace
}  // namespace ss::scan
