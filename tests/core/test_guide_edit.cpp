#include "core/groom/guide_edit.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ss::groom {
namespace {

float length(const Polyline& c) {
  float l = 0;
  for (std::size_t i = 1; i < c.size(); ++i) l += (c[i] - c[i - 1]).norm();
  return l;
}

Polyline line(int n, const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  Polyline c;
  for (int i = 0; i < n; ++i) c.push_back(a + (b - a) * (static_cast<float>(i) / (n - 1)));
  return c;
}

// A closed axis-aligned box [-h, h]^3 with outward, counter-clockwise faces, labelled Scalp on
// the top (y = h) corners and Body elsewhere.
std::shared_ptr<MeshData> box(float h) {
  auto mesh = std::make_shared<MeshData>();
  TriMesh& m = mesh->mesh;
  std::vector<TriMesh::VertexHandle> v;
  for (int i = 0; i < 8; ++i)
    v.push_back(m.add_vertex({i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h}));
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.add_face(v[q[0]], v[q[1]], v[q[2]]);
    m.add_face(v[q[0]], v[q[2]], v[q[3]]);
  }
  mesh->update_normals();
  for (int i = 0; i < 8; ++i)
    mesh->labels.push_back(
        static_cast<std::uint8_t>(i & 2 ? RegionLabel::Scalp : RegionLabel::Body));
  return mesh;
}

TEST(GuideEdit, ResampleKeepsEndsAndSpacing) {
  const Polyline c = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  const Polyline r = resample_polyline(c, 5);
  ASSERT_EQ(r.size(), 5u);
  EXPECT_EQ(r.front(), c.front());
  EXPECT_EQ(r.back(), c.back());
  for (std::size_t i = 1; i < r.size(); ++i) EXPECT_NEAR((r[i] - r[i - 1]).norm(), 0.5f, 1e-5f);
  EXPECT_EQ(resample_polyline({{1, 2, 3}}, 3).size(), 3u);
}

TEST(GuideEdit, StrokeIsLiftedOffTheSurfaceAndRooted) {
  std::vector<geom::SurfaceHit> stroke;
  for (int i = 0; i <= 10; ++i) {
    geom::SurfaceHit h;
    h.face = 0;
    h.point = Eigen::Vector3f(0.01f * i, 0, 0);
    h.normal = Eigen::Vector3f::UnitY();
    stroke.push_back(h);
  }
  GuideRoot root;
  root.position = Eigen::Vector3f(0, -0.02f, 0);
  const Polyline g = guide_from_stroke(stroke, 0.005f, root, 12);
  ASSERT_EQ(g.size(), 12u);
  EXPECT_EQ(g.front(), root.position);
  EXPECT_NEAR(g.back().y(), 0.005f, 1e-6f);
  EXPECT_NEAR(g.back().x(), 0.1f, 1e-6f);
  std::vector<geom::SurfaceHit> tiny(2, stroke[0]);
  root.position = stroke[0].point + Eigen::Vector3f(0, 0.005f, 0);
  EXPECT_TRUE(guide_from_stroke(tiny, 0.005f, root, 12).empty());
}

TEST(GuideEdit, SmoothKeepsRootAndStraightensWiggles) {
  Polyline zigzag;
  for (int i = 0; i < 20; ++i) zigzag.push_back({i % 2 ? 0.01f : -0.01f, -0.01f * i, 0});
  const Polyline s = smooth_polyline(zigzag, 5, 0.5f);
  EXPECT_EQ(s.front(), zigzag.front());
  EXPECT_LT(length(s), length(zigzag));
  const Polyline straight = line(8, {0, 0, 0}, {0, -0.1f, 0});
  for (const auto& [a, b] : {std::pair{straight, smooth_polyline(straight, 3, 1.f)}})
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_LT((a[i] - b[i]).norm(), 1e-6f);
  float before = 0, after = 0;
  for (std::size_t i = 1; i + 1 < s.size(); ++i) {
    before += (zigzag[i] - 0.5f * (zigzag[i - 1] + zigzag[i + 1])).norm();
    after += (s[i] - 0.5f * (s[i - 1] + s[i + 1])).norm();
  }
  EXPECT_LT(after, 0.5f * before);
}

TEST(GuideEdit, CutExtendAndDrag) {
  const Polyline c = line(11, {0, 0, 0}, {0, -0.2f, 0});
  const Polyline cut = cut_polyline(c, 0.25f);
  EXPECT_EQ(cut.size(), c.size());
  EXPECT_NEAR(length(cut), 0.05f, 1e-6f);
  const Polyline longer = extend_polyline(c, 0.1f);
  EXPECT_NEAR(length(longer), 0.3f, 1e-5f);
  EXPECT_NEAR(longer.back().y(), -0.3f, 1e-6f);
  EXPECT_NEAR(longer.back().x(), 0.f, 1e-7f);
  const Eigen::Vector3f target(0.05f, -0.1f, 0);
  const Polyline dragged = drag_point(c, 5, target, 3.f);
  EXPECT_EQ(dragged[5], target);
  EXPECT_EQ(dragged[0], c[0]);
  EXPECT_EQ(dragged[1], c[1]);  // 4 points away: outside the radius
  EXPECT_GT(dragged[4].x(), 0.f);
  EXPECT_LT(dragged[4].x(), 0.05f);
  EXPECT_EQ(drag_point(c, 0, Eigen::Vector3f(1, 0, 0), 1.f)[0], Eigen::Vector3f(1, 0, 0));
}

TEST(GuideEdit, PointsArePushedOutOfClosedMeshes) {
  geom::SurfaceQuery surface({geom::SurfaceMesh{box(0.1f), Eigen::Matrix4f::Identity(), 1}});
  Polyline c = {{0, 0.1f, 0}, {0, 0.05f, 0.02f}, {0.095f, 0.0f, 0.0f}, {0.3f, 0, 0}};
  keep_above_surface(c, surface, 0.004f);
  EXPECT_EQ(c[0], Eigen::Vector3f(0, 0.1f, 0));  // the root stays on the surface
  EXPECT_NEAR(c[1].y(), 0.104f, 1e-5f);
  EXPECT_NEAR(c[2].x(), 0.104f, 1e-5f);
  EXPECT_EQ(c[3], Eigen::Vector3f(0.3f, 0, 0));
}

TEST(GuideEdit, RootsSnapToTheLabelledRegion) {
  auto mesh = box(0.1f);
  const RegionSurface scalp(mesh);
  ASSERT_FALSE(scalp.empty());
  const auto root = scalp.snap(Eigen::Vector3f(0.02f, 0.5f, -0.03f));
  ASSERT_TRUE(root);
  EXPECT_LT((root->position - Eigen::Vector3f(0.02f, 0.1f, -0.03f)).norm(), 1e-6f);
  EXPECT_GE(root->face, 0);
  // The snapped face is one of the top faces, and the normal points up.
  for (auto v : mesh->mesh.fv_range(mesh->mesh.face_handle(root->face)))
    EXPECT_NEAR(mesh->mesh.point(v)[1], 0.1f, 1e-7f);
  EXPECT_GT(root->normal.y(), 0.5f);
  // A point below the box still snaps to the top: only the region counts.
  EXPECT_NEAR(scalp.snap(Eigen::Vector3f(0, -0.5f, 0))->position.y(), 0.1f, 1e-6f);
  EXPECT_TRUE(RegionSurface(mesh, RegionLabel::Hair).empty());
}

TEST(GuideEdit, SetEditsKeepRowsInStep) {
  auto mesh = box(0.1f);
  const RegionSurface scalp(mesh);
  GuideSetData g;
  g.mesh = 7;
  const auto r0 = scalp.snap({0.05f, 0.2f, 0});
  const auto r1 = scalp.snap({-0.04f, 0.2f, 0.02f});
  g = with_guide_added(g, line(5, r0->position, r0->position + Eigen::Vector3f(0.02f, 0.1f, 0)),
                       *r0, {1, 0, 0});
  g = with_guide_added(g, line(5, r1->position, r1->position + Eigen::Vector3f(0, 0.1f, 0)), *r1,
                       {0, 1, 0});
  EXPECT_EQ(g.curves.strand_count(), 2u);
  EXPECT_EQ(g.mesh, 7u);
  EXPECT_EQ(g.root_faces.size(), 2u);
  EXPECT_EQ(g.guide_colors.rows(), 2);
  EXPECT_EQ(g.root_faces[1], r1->face);

  const GuideSetData mirrored = with_guides_mirrored(g, {0}, scalp);
  ASSERT_EQ(mirrored.curves.strand_count(), 3u);
  const Polyline m = guide_curve(mirrored, 2);
  EXPECT_NEAR(m[0].x(), -0.05f, 1e-6f);
  EXPECT_NEAR(m.back().x(), -0.07f, 1e-6f);
  EXPECT_EQ(mirrored.guide_colors.row(2), g.guide_colors.row(0));

  const GuideSetData removed = with_guides_removed(mirrored, {0, 0});
  ASSERT_EQ(removed.curves.strand_count(), 2u);
  EXPECT_EQ(removed.root_faces[0], r1->face);
  EXPECT_EQ(removed.guide_colors.row(0), Eigen::RowVector3f(0, 1, 0));

  const GuideSetData recoloured = with_guide_color(removed, 1, {0, 0, 1});
  EXPECT_EQ(recoloured.guide_colors.row(1), Eigen::RowVector3f(0, 0, 1));
  const GuideSetData replaced =
      with_guide_replaced(recoloured, 0, line(3, r1->position, {0, 1, 0}));
  EXPECT_EQ(replaced.curves.strand_size(0), 3u);
  EXPECT_EQ(replaced.root_faces[0], r1->face);
  EXPECT_THROW(with_guide_replaced(replaced, 5, line(3, {0, 0, 0}, {0, 1, 0})),
               std::invalid_argument);
}

}  // namespace
}  // namespace ss::groom
