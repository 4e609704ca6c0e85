// Building a fit problem: views, visual hull volume, depth buffers, chamfer targets, bad input.
#include "core/fit/fit_problem.hpp"
#include "core/fit/fit_synthetic.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace ss::fit {
namespace {

const SyntheticFitScene& scene() {
  static const SyntheticFitScene s = [] {
    SyntheticFitSceneOptions o;
    o.strands = 150;
    o.views = 6;
    o.size = 96;
    return make_synthetic_fit_scene(o);
  }();
  return s;
}

FitProblemOptions coarse() {
  FitProblemOptions o;
  o.hull_cell = 0.008f;
  o.depth_size = 48;
  return o;
}

TEST(FitProblem, HullHoldsTheHairAndExcludesTheHeadAndTheOutside) {
  const FitProblem p = build_fit_problem(scene().views, scene().head, nullptr, coarse());
  ASSERT_EQ(p.views.size(), 6u);
  const StrandSetData& truth = scene().truth;
  std::size_t inside = 0, total = 0;
  for (std::size_t s = 0; s < truth.strand_count(); ++s)
    for (std::uint32_t i = truth.offsets[s] + 5; i < truth.offsets[s + 1]; ++i, ++total)
      inside += p.volume.sample(truth.positions.row(i).transpose()) < 0.004f;
  EXPECT_GT(static_cast<double>(inside) / total, 0.97);
  // The centre of the cranium is in the head, a point 40 cm to the side in nothing.
  EXPECT_GT(p.volume.sample(Eigen::Vector3f(0, 0, 0)), 0.02f);
  EXPECT_GT(p.volume.sample(Eigen::Vector3f(0.4f, 0, 0)), 0.1f);
  // Chamfer targets lie on the outside of the hair: near some truth point.
  ASSERT_GT(p.surface_samples.rows(), 50);
  std::vector<double> d;
  for (Eigen::Index m = 0; m < p.surface_samples.rows(); m += 5) {
    double best = 1e9;
    for (Eigen::Index i = 0; i < truth.positions.rows(); ++i)
      best =
          std::min(best, (truth.positions.row(i).cast<double>() - p.surface_samples.row(m)).norm());
    d.push_back(best);
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  EXPECT_LT(d[d.size() / 2], 0.02);
  // Depth where the hair mask is set.
  for (const FitView& v : p.views) {
    std::size_t hair = 0, with_depth = 0;
    for (int y = 0; y < v.height; ++y)
      for (int x = 0; x < v.width; ++x)
        if (v.mask_distance[static_cast<std::size_t>(y) * v.width + x] == 0) {
          ++hair;
          with_depth += std::isfinite(v.depth_at(x + 0.5, y + 0.5));
        }
    ASSERT_GT(hair, 0u);
    EXPECT_GT(static_cast<double>(with_depth) / hair, 0.95) << v.camera.name;
  }
}

TEST(FitProblem, ClosedHairMeshReplacesTheHull) {
  // A sphere of hair around the head top as the "scan".
  MeshData sphere;
  const int n = 24;
  std::vector<TriMesh::VertexHandle> vh;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j < 2 * n; ++j) {
      const double th = M_PI * i / n, ph = M_PI * j / n;
      vh.push_back(
          sphere.mesh.add_vertex({static_cast<float>(0.15 * std::sin(th) * std::cos(ph)),
                                  static_cast<float>(0.15 * std::cos(th)),
                                  static_cast<float>(0.15 * std::sin(th) * std::sin(ph))}));
    }
  const auto at = [&](int i, int j) { return vh[i * 2 * n + (j % (2 * n))]; };
  // Poles are collapsed rings: use a fan to keep the mesh manifold.
  MeshData closed;
  std::vector<TriMesh::VertexHandle> cv;
  cv.push_back(closed.mesh.add_vertex({0, 0.15f, 0}));
  for (int i = 1; i < n; ++i)
    for (int j = 0; j < 2 * n; ++j)
      cv.push_back(closed.mesh.add_vertex(sphere.mesh.point(at(i, j))));
  cv.push_back(closed.mesh.add_vertex({0, -0.15f, 0}));
  const auto ring = [&](int i, int j) { return cv[1 + (i - 1) * 2 * n + (j % (2 * n))]; };
  for (int j = 0; j < 2 * n; ++j) closed.mesh.add_face(cv[0], ring(1, j + 1), ring(1, j));
  for (int i = 1; i + 1 < n; ++i)
    for (int j = 0; j < 2 * n; ++j) {
      closed.mesh.add_face(ring(i, j), ring(i, j + 1), ring(i + 1, j + 1));
      closed.mesh.add_face(ring(i, j), ring(i + 1, j + 1), ring(i + 1, j));
    }
  for (int j = 0; j < 2 * n; ++j)
    closed.mesh.add_face(cv.back(), ring(n - 1, j), ring(n - 1, j + 1));
  closed.update_normals();
  const FitProblem p = build_fit_problem(scene().views, scene().head, &closed, coarse());
  EXPECT_EQ(p.hair_surface->mesh.n_faces(), closed.mesh.n_faces());
  EXPECT_LT(p.volume.sample(Eigen::Vector3f(0, 0.135f, 0)), 0.0f);  // in the shell
  EXPECT_GT(p.volume.sample(Eigen::Vector3f(0, 0.2f, 0)), 0.03f);   // beyond the scan
}

TEST(FitProblem, WeightsFollowMaskAndVariance) {
  std::vector<FitViewInput> views = {scene().views[0]};
  FitViewInput& v = views[0];
  std::size_t hair = 0;
  for (std::size_t i = 0; i < v.variance.size(); ++i) {
    v.variance[i] = (i % 2) ? 0.05f : 0.5f;
    hair += v.hair_mask[i] > 127 && std::isfinite(v.angle[i]);
  }
  ASSERT_GT(hair, 0u);
  const FitProblem p = build_fit_problem(views, scene().head, nullptr, coarse());
  for (std::size_t i = 0; i < v.variance.size(); ++i) {
    if (v.hair_mask[i] <= 127 || !std::isfinite(v.angle[i])) {
      EXPECT_EQ(p.views[0].weight[i], 0.0f);
    } else {
      EXPECT_FLOAT_EQ(p.views[0].weight[i], (i % 2) ? 1.0f : 4.0f / 100.0f);
    }
  }
}

TEST(FitProblem, BadInputNamesTheView) {
  const auto expect_error = [&](std::vector<FitViewInput> views, const std::string& part) {
    try {
      build_fit_problem(views, scene().head, nullptr, coarse());
      ADD_FAILURE() << "no error for " << part;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  std::vector<FitViewInput> views = scene().views;
  views[1].angle.resize(10);
  expect_error(views, "orientation map has 10 pixels");
  views = scene().views;
  views[2].variance[7] = NAN;
  expect_error(views, "view 2 (" + views[2].camera.name + "): variance at pixel (7, 0)");
  views = scene().views;
  views[0].hair_mask.pop_back();
  expect_error(views, "hair mask");
  views = scene().views;
  views[0].camera.fx = 0;
  expect_error(views, "focal length");
  expect_error({}, "no views");
  views = scene().views;
  for (auto& v : views) {
    std::fill(v.hair_mask.begin(), v.hair_mask.end(), 0);
    std::fill(v.body_mask.begin(), v.body_mask.end(), 0);
  }
  expect_error(views, "hair volume is empty");
  MeshData open = scene().head;
  open.mesh.request_face_status();
  open.mesh.request_edge_status();
  open.mesh.request_halfedge_status();
  open.mesh.request_vertex_status();
  open.mesh.delete_face(TriMesh::FaceHandle(0), false);
  open.mesh.garbage_collection();
  EXPECT_THROW(build_fit_problem(scene().views, open, nullptr, coarse()), std::invalid_argument);
}

}  // namespace
}  // namespace ss::fit
