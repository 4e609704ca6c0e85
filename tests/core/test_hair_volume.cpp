// Tests of the hair volume: its outer surface is one closed, oriented manifold around hair and
// head, labelled by part; the demo's strands lie inside it; points in the head or far away do
// not; the build is deterministic and refuses bad input.
#include "core/geom/hair_volume.hpp"

#include "core/geom/surface_query.hpp"
#include "core/synthetic/hairstyle.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>
#include <vector>

namespace ss::geom {
namespace {

using Vec3 = Eigen::Vector3f;

const std::shared_ptr<const MeshData>& demo_head() {
  static const std::shared_ptr<const MeshData> head(new MeshData(synthetic::make_head_bust()));
  return head;
}

const StrandSetData& demo_hair(synthetic::HairPreset preset) {
  static std::map<synthetic::HairPreset, StrandSetData> cache;
  auto it = cache.find(preset);
  if (it == cache.end())
    it = cache
             .emplace(preset,
                      synthetic::grow_hairstyle(*demo_head(), synthetic::hair_params(preset)))
             .first;
  return it->second;
}

const HairVolume& demo_volume() {
  static const HairVolume volume =
      build_hair_volume(*demo_head(), demo_hair(synthetic::HairPreset::Wavy));
  return volume;
}

// Connected components of the mesh by vertex adjacency.
int components(const TriMesh& m) {
  std::vector<int> seen(m.n_vertices(), 0);
  int count = 0;
  for (const auto v : m.vertices()) {
    if (seen[v.idx()]) continue;
    ++count;
    std::vector<TriMesh::VertexHandle> stack{v};
    seen[v.idx()] = 1;
    while (!stack.empty()) {
      const auto x = stack.back();
      stack.pop_back();
      for (const auto y : m.vv_range(x))
        if (!seen[y.idx()]) {
          seen[y.idx()] = 1;
          stack.push_back(y);
        }
    }
  }
  return count;
}

double enclosed_volume(const TriMesh& m) {
  double v = 0;
  for (const auto f : m.faces()) {
    Eigen::Vector3d p[3];
    int a = 0;
    for (const auto vh : m.fv_range(f)) {
      const auto& q = m.point(vh);
      p[a++] = Eigen::Vector3d(q[0], q[1], q[2]);
    }
    v += p[0].dot(p[1].cross(p[2])) / 6.0;
  }
  return v;
}

TEST(HairVolume, OuterSurfaceIsOneClosedOrientedManifold) {
  const HairVolume& vol = demo_volume();
  ASSERT_TRUE(vol.surface);
  const TriMesh& m = vol.surface->mesh;
  ASSERT_GT(m.n_faces(), 20000u);
  for (const auto h : m.halfedges()) ASSERT_FALSE(m.is_boundary(h));
  for (const auto v : m.vertices()) ASSERT_TRUE(m.is_manifold(v));
  EXPECT_EQ(components(m), 1);
  // Euler characteristic of one closed orientable surface: 2 - 2 genus.
  const long euler = static_cast<long>(m.n_vertices()) - static_cast<long>(m.n_edges()) +
                     static_cast<long>(m.n_faces());
  EXPECT_EQ(euler % 2, 0);
  EXPECT_LE(euler, 2);
  // Faces point outwards, and the volume holds the bust and more.
  const double head_volume = enclosed_volume(demo_head()->mesh);
  const double outer = enclosed_volume(m);
  EXPECT_GT(outer, head_volume * 1.05);
  EXPECT_LT(outer, head_volume * 2.0);
  SurfaceQuery q({SurfaceMesh{vol.surface}});
  EXPECT_TRUE(q.is_closed(0));
}

TEST(HairVolume, LabelsTellHairFromHead) {
  const HairVolume& vol = demo_volume();
  const MeshData& s = *vol.surface;
  ASSERT_TRUE(s.has_labels());
  EXPECT_GT(s.count_label(RegionLabel::Hair), s.labels.size() / 4);
  EXPECT_GT(s.count_label(RegionLabel::Face), 500u);
  EXPECT_GT(s.count_label(RegionLabel::Body), 5000u);
  SurfaceQuery head({SurfaceMesh{demo_head()}});
  // Head-labelled vertices lie on the head; hair vertices stand off it (a margin at least).
  std::size_t near_hair = 0, hair = 0;
  for (const auto vh : s.mesh.vertices()) {
    const auto& q = s.mesh.point(vh);
    const float d = head.closest_point(Vec3(q[0], q[1], q[2])).distance;
    const auto label = static_cast<RegionLabel>(s.labels[vh.idx()]);
    if (label == RegionLabel::Hair) {
      ++hair;
      near_hair += d < 0.002f;
    } else {
      ASSERT_LT(d, 0.002f) << "vertex " << vh.idx() << " labelled " << region_label_name(label);
    }
  }
  // Only where hair meets bare skin (the hairline, the nape) does the hair surface come close.
  EXPECT_LT(near_hair, hair * 3 / 100);
  // The head's labels carry over: face vertices in front, body below the chin.
  for (const auto vh : s.mesh.vertices()) {
    const auto& q = s.mesh.point(vh);
    if (s.labels[vh.idx()] == static_cast<std::uint8_t>(RegionLabel::Body)) {
      ASSERT_LT(q[1], 0.0f);
    }
  }
}

// At least 99 % of the strand points (roots aside) inside, by the volume's field and by the
// meshes (inside the outer surface, outside the head).
void expect_contains(const HairVolume& v, const StrandSetData& hair) {
  EXPECT_GE(hair_volume_inside_fraction(v, hair), 0.99);
  SurfaceQuery outer({SurfaceMesh{v.surface}}), head({SurfaceMesh{demo_head()}});
  std::size_t inside = 0, total = 0;
  for (std::size_t s = 0; s < hair.strand_count(); s += 37)
    for (std::uint32_t i = hair.offsets[s] + 1; i < hair.offsets[s + 1]; i += 3) {
      const Vec3 p = hair.positions.row(i).transpose();
      inside += outer.inside(p) && !head.inside(p);
      ++total;
    }
  EXPECT_GE(static_cast<double>(inside), 0.99 * static_cast<double>(total));
}

TEST(HairVolume, ContainsTheDemoStrands) {
  expect_contains(demo_volume(), demo_hair(synthetic::HairPreset::Wavy));
  const StrandSetData& curly = demo_hair(synthetic::HairPreset::Curly);
  expect_contains(build_hair_volume(*demo_head(), curly), curly);
}

TEST(HairVolume, PointsInTheHeadOrAwayAreOutside) {
  const HairVolume& vol = demo_volume();
  EXPECT_FALSE(is_inside_hair_volume(vol, Vec3(0, 0, 0)));          // centre of the cranium
  EXPECT_FALSE(is_inside_hair_volume(vol, Vec3(0, -0.3f, 0)));      // the chest
  EXPECT_FALSE(is_inside_hair_volume(vol, Vec3(0, 0.5f, 0)));       // above the hair
  EXPECT_FALSE(is_inside_hair_volume(vol, Vec3(0, -0.05f, 0.2f)));  // in front of the face
  EXPECT_FALSE(is_inside_hair_volume(vol, Vec3(10, 0, 0)));         // off the grid
  // Just above the crown, between scalp and hair: inside.
  SurfaceQuery head({SurfaceMesh{demo_head()}});
  const SurfaceHit crown = head.pick(Vec3(0, 1, -0.01f), Vec3(0, -1, 0));
  ASSERT_TRUE(crown.valid());
  EXPECT_TRUE(is_inside_hair_volume(vol, crown.point + 0.003f * crown.normal));
  EXPECT_FALSE(is_inside_hair_volume(vol, crown.point - 0.003f * crown.normal));
  // The head distance grid agrees with the exact distance near the surface.
  for (float off : {-0.004f, -0.001f, 0.001f, 0.004f}) {
    const Vec3 p = crown.point + off * crown.normal;
    EXPECT_NEAR(vol.head_distance.sample(p), head.signed_distance(p), 5e-4f) << off;
  }
}

TEST(HairVolume, DeterministicForAnyThreadCount) {
  const StrandSetData& hair = demo_hair(synthetic::HairPreset::Wavy);
  HairVolumeOptions o;
  o.cell = 0.008f;  // coarse: the point is equality, not detail
  const HairVolume a = build_hair_volume(*demo_head(), hair, o);
  HairVolume b;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    b = build_hair_volume(*demo_head(), hair, o);
  }
  ASSERT_EQ(a.field.node_count(), b.field.node_count());
  EXPECT_EQ(
      std::memcmp(a.field.values.get(), b.field.values.get(), sizeof(float) * a.field.node_count()),
      0);
  ASSERT_EQ(a.surface->mesh.n_vertices(), b.surface->mesh.n_vertices());
  ASSERT_EQ(a.surface->mesh.n_faces(), b.surface->mesh.n_faces());
  for (const auto vh : a.surface->mesh.vertices())
    ASSERT_EQ(a.surface->mesh.point(vh), b.surface->mesh.point(vh));
  EXPECT_EQ(a.surface->labels, b.surface->labels);
}

TEST(HairVolume, RejectsBadInput) {
  const StrandSetData& hair = demo_hair(synthetic::HairPreset::Wavy);
  EXPECT_THROW(build_hair_volume(*demo_head(), StrandSetData{}), std::invalid_argument);
  StrandSetData nan = StrandSetData::from_polylines({{Vec3(0, 0.2f, 0), Vec3(0, NAN, 0)}});
  EXPECT_THROW(build_hair_volume(*demo_head(), nan), std::invalid_argument);
  EXPECT_THROW(build_hair_volume(MeshData{}, hair), std::invalid_argument);
  HairVolumeOptions o;
  o.cell = 0;
  EXPECT_THROW(build_hair_volume(*demo_head(), hair, o), std::invalid_argument);
  o = {};
  o.margin = -1;
  EXPECT_THROW(build_hair_volume(*demo_head(), hair, o), std::invalid_argument);
  o = {};
  o.max_nodes = 1000;
  EXPECT_THROW(build_hair_volume(*demo_head(), hair, o), std::invalid_argument);
  // An open head has no inside.
  MeshData open;
  std::vector<TriMesh::VertexHandle> h;
  for (const auto& p : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)})
    h.push_back(open.mesh.add_vertex(TriMesh::Point(p.x(), p.y(), p.z())));
  open.mesh.add_face(h[0], h[1], h[2]);
  EXPECT_THROW(build_hair_volume(open, hair), std::invalid_argument);
}

}  // namespace
}  // namespace ss::geom
