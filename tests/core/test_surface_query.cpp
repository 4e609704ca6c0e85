// Tests of the Embree surface queries: picking, closest points, inside/outside and signed
// distance on meshes whose answers are known exactly (a cube, an icosphere), payload-keyed
// updates and scene synchronisation, thread safety and bad input.
#include "core/geom/surface_query.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <vector>

namespace ss::geom {
namespace {

using Vec3 = Eigen::Vector3f;

MeshData mesh_from(const std::vector<Vec3>& points, const std::vector<std::array<int, 3>>& tris) {
  MeshData data;
  std::vector<TriMesh::VertexHandle> h;
  for (const Vec3& p : points)
    h.push_back(data.mesh.add_vertex(TriMesh::Point(p.x(), p.y(), p.z())));
  for (const auto& t : tris) EXPECT_TRUE(data.mesh.add_face(h[t[0]], h[t[1]], h[t[2]]).is_valid());
  data.update_normals();
  return data;
}

// Axis-aligned cube of half size `a` centred at the origin, outward counter-clockwise faces.
std::shared_ptr<MeshData> cube(float a = 0.5f) {
  std::vector<Vec3> p;
  for (int i = 0; i < 8; ++i) p.emplace_back(i & 1 ? a : -a, i & 2 ? a : -a, i & 4 ? a : -a);
  const std::vector<std::array<int, 3>> t = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},
                                             {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},
                                             {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return std::make_shared<MeshData>(mesh_from(p, t));
}

// Icosphere of radius r, `levels` subdivisions.
std::shared_ptr<MeshData> icosphere(float r, int levels) {
  const float g = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<Vec3> p = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                         {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  std::vector<std::array<int, 3>> t = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (Vec3& v : p) v.normalize();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    const auto middle = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      p.push_back((p[a] + p[b]).normalized());
      return mid[key] = static_cast<int>(p.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& f : t) {
      const int a = middle(f[0], f[1]), b = middle(f[1], f[2]), c = middle(f[2], f[0]);
      next.push_back({f[0], a, c});
      next.push_back({f[1], b, a});
      next.push_back({f[2], c, b});
      next.push_back({a, b, c});
    }
    t.swap(next);
  }
  for (Vec3& v : p) v *= r;
  return std::make_shared<MeshData>(mesh_from(p, t));
}

Vec3 corner(const MeshData& m, int face, int c) {
  int k = 0;
  for (const auto vh : m.mesh.fv_range(TriMesh::FaceHandle(face)))
    if (k++ == c) {
      const auto& q = m.mesh.point(vh);
      return Vec3(q[0], q[1], q[2]);
    }
  return Vec3::Zero();
}

TEST(SurfaceQuery, PicksTheCubeExactly) {
  auto box = cube();
  SurfaceQuery q({SurfaceMesh{box, Eigen::Matrix4f::Identity(), 42}});
  ASSERT_EQ(q.mesh_count(), 1u);
  EXPECT_TRUE(q.is_closed(0));

  const SurfaceHit top = q.pick(Vec3(0.1f, 0.2f, 5.0f), Vec3(0, 0, -2));
  ASSERT_TRUE(top.valid());
  EXPECT_EQ(top.mesh, 0);
  EXPECT_EQ(top.tag, 42u);
  EXPECT_NEAR(top.distance, 4.5f, 1e-5f);
  EXPECT_TRUE(top.point.isApprox(Vec3(0.1f, 0.2f, 0.5f), 1e-5f));
  EXPECT_TRUE(top.normal.isApprox(Vec3(0, 0, 1), 1e-5f));
  // The barycentric weights rebuild the point from the face's own corners.
  const Vec3 rebuilt = top.barycentric.x() * corner(*box, top.face, 0) +
                       top.barycentric.y() * corner(*box, top.face, 1) +
                       top.barycentric.z() * corner(*box, top.face, 2);
  EXPECT_TRUE(rebuilt.isApprox(top.point, 1e-5f));
  EXPECT_NEAR(top.barycentric.sum(), 1.0f, 1e-5f);
  EXPECT_GE(top.barycentric.minCoeff(), -1e-6f);

  // From inside, the first face in the way; both sides of faces are hit.
  const SurfaceHit side = q.pick(Vec3(0, 0, 0), Vec3(1, 0, 0));
  ASSERT_TRUE(side.valid());
  EXPECT_NEAR(side.distance, 0.5f, 1e-6f);
  EXPECT_TRUE(side.normal.isApprox(Vec3(1, 0, 0), 1e-5f));

  EXPECT_FALSE(q.pick(Vec3(2, 2, 2), Vec3(1, 0, 0)).valid());                  // points away
  EXPECT_FALSE(q.pick(Vec3(0.1f, 0.2f, 5.0f), Vec3(0, 0, -1), 4.4f).valid());  // too short
  EXPECT_FALSE(q.pick(Vec3(0, 0, 5), Vec3(0, 0, 0)).valid());                  // no direction
}

TEST(SurfaceQuery, ClosestPointsOnTheCube) {
  SurfaceQuery q({SurfaceMesh{cube()}});
  struct Case {
    Vec3 p, closest;
  };
  const Case cases[] = {{{2, 0.1f, 0.2f}, {0.5f, 0.1f, 0.2f}},
                        {{0.3f, 0, 0.05f}, {0.5f, 0, 0.05f}},  // from inside
                        {{1, 1, 1}, {0.5f, 0.5f, 0.5f}},       // a corner
                        {{0.2f, -3, 2}, {0.2f, -0.5f, 0.5f}},  // an edge
                        {{-0.1f, 0.45f, 0.3f}, {-0.1f, 0.5f, 0.3f}}};
  for (const Case& c : cases) {
    const SurfaceHit hit = q.closest_point(c.p);
    ASSERT_TRUE(hit.valid());
    EXPECT_TRUE(hit.point.isApprox(c.closest, 1e-5f)) << hit.point.transpose();
    EXPECT_NEAR(hit.distance, (c.p - c.closest).norm(), 1e-5f);
  }
  EXPECT_FALSE(q.closest_point(Vec3(2, 0, 0), 1.4f).valid());
  EXPECT_TRUE(q.closest_point(Vec3(2, 0, 0), 1.6f).valid());
  EXPECT_NEAR(q.signed_distance(Vec3(2, 0, 0)), 1.5f, 1e-5f);
  EXPECT_NEAR(q.signed_distance(Vec3(0.3f, 0, 0)), -0.2f, 1e-5f);
}

TEST(SurfaceQuery, InsideOutsideAndCrossings) {
  auto sphere = icosphere(0.3f, 3);
  SurfaceQuery q({SurfaceMesh{cube()},
                  SurfaceMesh{sphere, Eigen::Affine3f(Eigen::Translation3f(3, 0, 0)).matrix()}});
  EXPECT_TRUE(q.is_closed(0));
  EXPECT_TRUE(q.is_closed(1));
  std::mt19937 gen(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p(u(gen), u(gen), u(gen));
    const float m = p.cwiseAbs().maxCoeff();
    if (std::abs(m - 0.5f) < 1e-3f) continue;
    ASSERT_EQ(q.inside(p, 0), m < 0.5f) << p.transpose();
    ASSERT_EQ(q.inside(p), m < 0.5f);
    ++checked;
  }
  EXPECT_GT(checked, 1900);
  // Points on lines through the cube's edges and corners still classify (majority of rays).
  EXPECT_TRUE(q.inside(Vec3(0, 0, 0)));
  EXPECT_TRUE(q.inside(Vec3(0.25f, 0.25f, 0.25f)));
  // The sphere, moved by its transform; the inscribed polyhedron is inside radius 0.3.
  EXPECT_TRUE(q.inside(Vec3(3.0f, 0.0f, 0.29f), 1));
  EXPECT_FALSE(q.inside(Vec3(3.0f, 0.0f, 0.31f), 1));
  EXPECT_FALSE(q.inside(Vec3(3.0f, 0.0f, 0.0f), 0));
  EXPECT_TRUE(q.inside(Vec3(3.0f, 0.1f, 0.0f)));

  const auto hits = q.crossings(Vec3(-5, 0.1f, 0.2f), Vec3(1, 0, 0));
  ASSERT_EQ(hits.size(), 4u);  // cube in and out, sphere in and out
  EXPECT_NEAR(hits[0].distance, 4.5f, 1e-5f);
  EXPECT_NEAR(hits[1].distance, 5.5f, 1e-5f);
  EXPECT_EQ(hits[0].mesh, 0);
  EXPECT_EQ(hits[2].mesh, 1);
  EXPECT_EQ(q.crossings(Vec3(-5, 0.1f, 0.2f), Vec3(1, 0, 0), 100, 1).size(), 2u);
  EXPECT_EQ(q.crossings(Vec3(-5, 0.1f, 0.2f), Vec3(1, 0, 0), 5.0f).size(), 1u);
}

TEST(SurfaceQuery, ClosestPointOnASphereMatchesBruteForce) {
  auto sphere = icosphere(0.2f, 3);
  SurfaceQuery q({SurfaceMesh{sphere}});
  std::mt19937 gen(3);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p(u(gen), u(gen), u(gen));
    // Brute force over every face, sampling each triangle densely enough for 1e-4 m.
    float best = std::numeric_limits<float>::infinity();
    for (const auto fh : sphere->mesh.faces()) {
      const Vec3 a = corner(*sphere, fh.idx(), 0), b = corner(*sphere, fh.idx(), 1),
                 c = corner(*sphere, fh.idx(), 2);
      const Vec3 n = (b - a).cross(c - a).normalized();
      const Vec3 proj = p - (p - a).dot(n) * n;
      const auto inside_edge = [&](const Vec3& x, const Vec3& y) {
        return (y - x).cross(proj - x).dot(n) >= 0;
      };
      float d;
      if (inside_edge(a, b) && inside_edge(b, c) && inside_edge(c, a)) {
        d = std::abs((p - a).dot(n));
      } else {
        d = std::numeric_limits<float>::infinity();
        for (const auto& [x, y] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
          const float t = std::clamp((p - x).dot(y - x) / (y - x).squaredNorm(), 0.0f, 1.0f);
          d = std::min(d, (p - (x + t * (y - x))).norm());
        }
      }
      best = std::min(best, d);
    }
    const SurfaceHit hit = q.closest_point(p);
    ASSERT_TRUE(hit.valid());
    EXPECT_NEAR(hit.distance, best, 1e-5f);
    EXPECT_NEAR((hit.point - p).norm(), hit.distance, 1e-5f);
    // Against the true sphere: the polyhedron is within its chord error of it.
    EXPECT_NEAR(hit.distance, std::abs(p.norm() - 0.2f), 2.5e-3f);
    EXPECT_EQ(q.signed_distance(p) < 0, q.inside(p));
    if (p.norm() < 0.2f - 2.5e-3f) {
      EXPECT_TRUE(q.inside(p));
    }
    if (p.norm() > 0.2f) {
      EXPECT_FALSE(q.inside(p));
    }
  }
}

TEST(SurfaceQuery, RebuildsOnlyChangedPayloads) {
  auto a = cube(0.5f), b = icosphere(0.3f, 2);
  SurfaceQuery q;
  EXPECT_EQ(q.mesh_count(), 0u);
  EXPECT_FALSE(q.pick(Vec3(0, 0, 5), Vec3(0, 0, -1)).valid());
  EXPECT_EQ(q.set_meshes({SurfaceMesh{a}, SurfaceMesh{b}}), 2u);
  EXPECT_EQ(q.set_meshes({SurfaceMesh{a}, SurfaceMesh{b}}), 0u);  // same pointers
  EXPECT_EQ(q.set_meshes({SurfaceMesh{b}, SurfaceMesh{a}}), 0u);  // reordered
  EXPECT_EQ(q.pick(Vec3(0, 0, 5), Vec3(0, 0, -1)).mesh, 1);       // the cube, now second
  EXPECT_NEAR(q.pick(Vec3(0, 0, 5), Vec3(0, 0, -1)).distance, 4.5f, 1e-5f);
  // An edit makes a new payload: only it is rebuilt; a moved mesh is rebuilt too.
  auto a2 = cube(1.0f);
  EXPECT_EQ(q.set_meshes({SurfaceMesh{b}, SurfaceMesh{a2}}), 1u);
  EXPECT_NEAR(q.pick(Vec3(0, 0, 5), Vec3(0, 0, -1)).distance, 4.0f, 1e-5f);
  const Eigen::Matrix4f up = Eigen::Affine3f(Eigen::Translation3f(0, 0, 1)).matrix();
  EXPECT_EQ(q.set_meshes({SurfaceMesh{b}, SurfaceMesh{a2, up}}), 1u);
  EXPECT_NEAR(q.pick(Vec3(0, 0, 5), Vec3(0, 0, -1)).distance, 3.0f, 1e-5f);
  EXPECT_EQ(q.set_meshes({SurfaceMesh{nullptr}, SurfaceMesh{b}}), 0u);
  EXPECT_EQ(q.pick(Vec3(0, 0, 5), Vec3(0, 0, -1)).mesh, 1);
  EXPECT_EQ(q.set_meshes({}), 0u);
  EXPECT_FALSE(q.closest_point(Vec3::Zero()).valid());
  EXPECT_TRUE(std::isinf(q.signed_distance(Vec3::Zero())));
}

TEST(SurfaceQuery, FollowsTheSceneGraph) {
  Scene scene;
  Transform t;
  t.translation = Vec3(0, 2, 0);
  t.scale = Vec3::Constant(2);
  const NodeId box = scene.add("Box", std::shared_ptr<const MeshData>(cube(0.5f)), 0, t);
  const NodeId hidden = scene.add("Ball", std::shared_ptr<const MeshData>(icosphere(0.3f, 1)));
  scene.set_visible(hidden, false);
  scene.add("Strands", std::make_shared<const StrandSetData>());
  SurfaceQuery q;
  EXPECT_EQ(q.sync(scene), 1u);
  const SurfaceHit hit = q.pick(Vec3(0, 10, 0), Vec3(0, -1, 0));
  ASSERT_TRUE(hit.valid());
  EXPECT_EQ(hit.tag, box);
  EXPECT_NEAR(hit.point.y(), 3.0f, 1e-5f);  // scaled by 2, moved up by 2
  EXPECT_EQ(q.sync(scene), 0u);             // nothing changed
  EXPECT_EQ(q.sync(scene, false), 1u);      // the hidden ball joins
  EXPECT_EQ(q.mesh_count(), 2u);
  t.translation = Vec3(0, 0, 0);
  scene.set_transform(box, t);
  EXPECT_EQ(q.sync(scene), 1u);
  EXPECT_NEAR(q.pick(Vec3(0, 10, 0), Vec3(0, -1, 0)).point.y(), 1.0f, 1e-5f);
}

TEST(SurfaceQuery, OpenMeshesHaveNoInside) {
  // The cube without its top.
  std::vector<Vec3> p;
  for (int i = 0; i < 8; ++i)
    p.emplace_back(i & 1 ? 0.5f : -0.5f, i & 2 ? 0.5f : -0.5f, i & 4 ? 0.5f : -0.5f);
  auto open = std::make_shared<MeshData>(mesh_from(p, {{0, 2, 1},
                                                       {1, 2, 3},
                                                       {0, 1, 4},
                                                       {1, 5, 4},
                                                       {2, 6, 3},
                                                       {3, 6, 7},
                                                       {0, 4, 2},
                                                       {2, 4, 6},
                                                       {1, 3, 5},
                                                       {3, 7, 5}}));
  SurfaceQuery q({SurfaceMesh{open}});
  EXPECT_FALSE(q.is_closed(0));
  EXPECT_FALSE(q.inside(Vec3(0, 0, 0)));
  EXPECT_GT(q.signed_distance(Vec3(0, 0, 0)), 0.0f);
  EXPECT_TRUE(q.pick(Vec3(0, 0, 0), Vec3(1, 0, 0)).valid());
}

TEST(SurfaceQuery, ConcurrentQueriesAgreeWithSerialOnes) {
  SurfaceQuery q({SurfaceMesh{icosphere(0.25f, 4)}, SurfaceMesh{cube(0.2f)}});
  constexpr int n = 4000;
  std::vector<Vec3> points(n);
  std::mt19937 gen(11);
  std::uniform_real_distribution<float> u(-0.4f, 0.4f);
  for (Vec3& p : points) p = Vec3(u(gen), u(gen), u(gen));
  std::vector<float> serial(n), parallel(n);
  std::vector<int> serial_face(n), parallel_face(n);
  for (int i = 0; i < n; ++i) {
    serial[i] = q.signed_distance(points[i]);
    serial_face[i] = q.pick(points[i], Vec3(0.3f, 1, 0.2f)).face;
  }
  tbb::parallel_for(0, n, [&](int i) {
    parallel[i] = q.signed_distance(points[i]);
    parallel_face[i] = q.pick(points[i], Vec3(0.3f, 1, 0.2f)).face;
  });
  EXPECT_EQ(serial, parallel);
  EXPECT_EQ(serial_face, parallel_face);
}

TEST(SurfaceQuery, RejectsBadInput) {
  auto bad = cube();
  bad->mesh.set_point(TriMesh::VertexHandle(3),
                      TriMesh::Point(std::numeric_limits<float>::quiet_NaN(), 0, 0));
  SurfaceQuery q;
  EXPECT_THROW(q.set_meshes({SurfaceMesh{bad}}), std::invalid_argument);
  EXPECT_EQ(q.mesh_count(), 0u);
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m(0, 3) = std::numeric_limits<float>::infinity();
  EXPECT_THROW(q.set_meshes({SurfaceMesh{cube(), m}}), std::invalid_argument);
  // A failed update leaves a usable, empty query.
  q.set_meshes({SurfaceMesh{cube()}});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(q.pick(Vec3(nan, 0, 0), Vec3(1, 0, 0)).valid());
  EXPECT_FALSE(q.closest_point(Vec3(0, nan, 0)).valid());
  EXPECT_FALSE(q.inside(Vec3(0, 0, nan)));
  EXPECT_TRUE(q.crossings(Vec3(0, 0, 0), Vec3(nan, 0, 0)).empty());
  EXPECT_THROW(q.mesh(5), std::out_of_range);
}

}  // namespace
}  // namespace ss::geom
