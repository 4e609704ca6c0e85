// Tests of fibre interpolation: weights, exact reproduction of a guide at its own root, shapes
// following the curvature of the head (a sphere), containment in the demo's hair volume, the
// clump / frizz / length options, determinism across thread counts and bad input.
#include "core/groom/fibre_interpolation.hpp"

#include "core/synthetic/demo_scene.hpp"
#include "core/synthetic/hairstyle.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace ss::groom {
namespace {

using Vec3 = Eigen::Vector3f;

struct Demo {
  MeshData head = synthetic::make_head_bust();
  StrandSetData hair;
  GuideSetData guides;
  ScalpFrameField field;
  geom::HairVolume volume;
  Demo() {
    hair = synthetic::grow_hairstyle(head, synthetic::hair_params(synthetic::HairPreset::Wavy));
    guides = synthetic::pick_guides(hair, head, 1, 48);
    std::vector<Vec3> scalp;
    for (const auto vh : head.mesh.vertices())
      if (head.labels[vh.idx()] == static_cast<std::uint8_t>(RegionLabel::Scalp)) {
        const auto& q = head.mesh.point(vh);
        scalp.emplace_back(q[0], q[1], q[2]);
      }
    PointMatrix pts(static_cast<Eigen::Index>(scalp.size()), 3);
    for (std::size_t i = 0; i < scalp.size(); ++i)
      pts.row(static_cast<Eigen::Index>(i)) = scalp[i].transpose();
    field = fit_scalp_frame_field(pts);
    volume = geom::build_hair_volume(head, hair);
  }
};

const Demo& demo() {
  static const Demo d;
  return d;
}

const GuideShapes& demo_shapes() {
  static const GuideShapes s =
      prepare_guides(demo().guides.curves, demo().guides.curves.root_normals, demo().field, 100);
  return s;
}

// Roots at the guides' own roots, with their normals.
ScalpSamples guide_roots(const GuideSetData& g) {
  ScalpSamples s;
  const std::size_t G = g.curves.strand_count();
  s.positions.resize(static_cast<Eigen::Index>(G), 3);
  for (std::size_t i = 0; i < G; ++i)
    s.positions.row(static_cast<Eigen::Index>(i)) = g.curves.root(i).transpose();
  s.normals = g.curves.root_normals;
  s.faces = g.root_faces;
  s.barycentric = g.root_barycentric;
  return s;
}

float arc_length(const StrandSetData& s, std::size_t i) {
  float len = 0;
  for (std::uint32_t k = s.offsets[i] + 1; k < s.offsets[i + 1]; ++k)
    len += (s.positions.row(k) - s.positions.row(k - 1)).norm();
  return len;
}

TEST(FibreInterpolation, WeightsSumToOneOverTheNearestGuides) {
  const Demo& d = demo();
  const GuideShapes& shapes = demo_shapes();
  const ScalpSamples roots = sample_scalp(d.head, 2000);
  const std::size_t G = shapes.size();
  for (auto scheme : {FibreWeighting::InverseDistance, FibreWeighting::InverseSquaredDistance,
                      FibreWeighting::Barycentric}) {
    BindingOptions o;
    o.weighting = scheme;
    const FibreBinding b = bind_fibres(roots, shapes.roots, d.field, o);
    ASSERT_EQ(b.size(), roots.size());
    EXPECT_TRUE(b.matches(shapes.roots, o));
    std::size_t triangle_bound = 0;
    for (std::size_t s = 0; s < roots.size(); ++s) {
      const Vec3 r = roots.positions.row(static_cast<Eigen::Index>(s)).transpose();
      std::vector<std::pair<float, std::uint32_t>> by_distance;
      for (std::uint32_t g = 0; g < G; ++g)
        by_distance.emplace_back((Vec3(shapes.roots.row(g).transpose()) - r).norm(), g);
      std::sort(by_distance.begin(), by_distance.end());
      EXPECT_EQ(b.nearest[s], by_distance[0].second);
      float sum = 0;
      for (int i = 0; i < FibreBinding::kMaxGuides; ++i) {
        ASSERT_GE(b.weights[s][i], 0.0f);
        ASSERT_LT(b.guides[s][i], G);
        sum += b.weights[s][i];
      }
      ASSERT_NEAR(sum, 1.0f, 1e-5f);
      if (scheme == FibreWeighting::Barycentric) {
        triangle_bound += b.weights[s][3] == 0 && b.weights[s][2] > 0;
        continue;
      }
      if (by_distance[0].first == 0) {  // at a guide root: that guide alone
        ASSERT_EQ(b.weights[s][0], 1.0f);
        continue;
      }
      // The four nearest guides, weights falling with distance as 1/d or 1/d^2.
      const double p = scheme == FibreWeighting::InverseDistance ? 1.0 : 2.0;
      for (int i = 0; i < 4; ++i) {
        ASSERT_EQ(b.guides[s][i], by_distance[i].second);
        const double expect = std::pow(by_distance[0].first / by_distance[i].first, p);
        ASSERT_NEAR(b.weights[s][i] / b.weights[s][0], expect, 1e-4);
      }
    }
    if (scheme == FibreWeighting::Barycentric) {
      EXPECT_GT(triangle_bound, roots.size() * 9 / 10);
    }
  }
  // Fewer neighbours than asked when there are fewer guides.
  BindingOptions o;
  o.neighbours = 3;
  const FibreBinding b3 = bind_fibres(roots, shapes.roots.topRows(2), d.field, o);
  for (std::size_t s = 0; s < b3.size(); ++s) ASSERT_EQ(b3.weights[s][2], 0.0f);
}

TEST(FibreInterpolation, AFibreAtAGuideRootReproducesTheGuide) {
  const Demo& d = demo();
  const GuideShapes& shapes = demo_shapes();
  const ScalpSamples roots = guide_roots(d.guides);
  FibreOptions fo;
  for (auto scheme : {FibreWeighting::InverseDistance, FibreWeighting::InverseSquaredDistance,
                      FibreWeighting::Barycentric})
    for (const geom::HairVolume* volume :
         {static_cast<const geom::HairVolume*>(nullptr), &d.volume}) {
      BindingOptions o;
      o.weighting = scheme;
      const FibreBinding b = bind_fibres(roots, shapes.roots, d.field, o);
      for (std::size_t s = 0; s < b.size(); ++s) {
        ASSERT_EQ(b.guides[s][0], s);
        ASSERT_EQ(b.weights[s][0], 1.0f);
      }
      const StrandSetData f = interpolate_fibres(roots, b, shapes, fo, volume);
      ASSERT_EQ(f.offsets, d.guides.curves.offsets);
      const float err = (f.positions - d.guides.curves.positions).cwiseAbs().maxCoeff();
      EXPECT_LT(err, 2e-6f) << fibre_weighting_name(scheme) << (volume ? " contained" : "");
      EXPECT_EQ(f.root_normals, roots.normals);
    }
}

TEST(FibreInterpolation, ShapesFollowTheCurvatureOfASphere) {
  // Scalp points of a sphere of radius 0.1 around the origin.
  PointMatrix sphere(400, 3);
  for (int i = 0; i < 400; ++i) {
    const float z = 1.0f - (i + 0.5f) / 200.0f, r = std::sqrt(1 - z * z), a = 2.39996323f * i;
    sphere.row(i) = 0.1f * Eigen::RowVector3f(r * std::cos(a), z, r * std::sin(a));
  }
  const ScalpFrameField field = fit_scalp_frame_field(sphere);
  EXPECT_LT(field.centre.norm(), 1e-4f);
  // One guide at the back of the crown: lifted off the sphere and swept along its tangent.
  const Vec3 a = Vec3(0.1f, 0.7f, -0.7f).normalized() * 0.1f, na = a.normalized();
  const Eigen::Matrix3f fa = root_frame(field, a, na);
  std::vector<Vec3> curve;
  for (int k = 0; k < 30; ++k) {
    const float s = static_cast<float>(k) / 29.0f;
    curve.push_back(a + fa * Vec3(0.08f * s * s, -0.02f * s, 0.03f * s));
  }
  StrandSetData guide = StrandSetData::from_polylines({curve});
  const PointMatrix normal = na.transpose();
  const GuideShapes shapes = prepare_guides(guide, normal, field, 30);
  // Fibres elsewhere on the sphere take that one guide with weight 1.
  const Vec3 dirs[] = {
      {0.6f, 0.6f, -0.5f}, {-0.7f, 0.3f, -0.6f}, {0, 0.2f, -1}, {0.9f, -0.1f, 0.2f}};
  ScalpSamples roots;
  roots.positions.resize(4, 3);
  roots.normals.resize(4, 3);
  for (int i = 0; i < 4; ++i) {
    roots.normals.row(i) = dirs[i].normalized().transpose();
    roots.positions.row(i) = 0.1f * dirs[i].normalized().transpose();
  }
  roots.faces.assign(4, 0);
  roots.barycentric = PointMatrix::Zero(4, 3);
  const FibreBinding b = bind_fibres(roots, shapes.roots, field);
  const StrandSetData f = interpolate_fibres(roots, b, shapes, [] {
    FibreOptions o;
    o.points = 30;
    return o;
  }());
  for (int i = 0; i < 4; ++i) {
    const Vec3 r = roots.positions.row(i).transpose(), n = roots.normals.row(i).transpose();
    for (int k = 0; k < 30; ++k) {
      const Vec3 p = f.positions.row(30 * i + k).transpose();
      // Same distance from the centre and same angle to the local normal as the guide point.
      EXPECT_NEAR(p.norm(), curve[k].norm(), 2e-6f) << i << " " << k;
      if (k > 0) {
        const float guide_cos = (curve[k] - a).normalized().dot(na);
        EXPECT_NEAR((p - r).normalized().dot(n), guide_cos, 1e-5f);
        EXPECT_NEAR((p - r).norm(), (curve[k] - a).norm(), 1e-6f);
      }
    }
    // The rotated copy is a rigid motion of the guide: all pairwise distances kept.
    for (int k = 1; k < 30; ++k)
      EXPECT_NEAR((f.positions.row(30 * i + k) - f.positions.row(30 * i + k - 1)).norm(),
                  (curve[k] - curve[k - 1]).norm(), 1e-6f);
  }
  // Frames vary smoothly: nearby roots get nearby frames.
  const Vec3 r0 = Vec3(0.3f, 0.5f, -0.8f).normalized() * 0.1f;
  const Vec3 r1 = (r0 + Vec3(0.001f, 0, 0.0005f)).normalized() * 0.1f;
  EXPECT_LT(
      (root_frame(field, r0, r0.normalized()) - root_frame(field, r1, r1.normalized())).norm(),
      0.05f);
  EXPECT_TRUE((fa.transpose() * fa).isIdentity(1e-5f));
  EXPECT_NEAR(fa.determinant(), 1.0f, 1e-5f);
}

TEST(FibreInterpolation, FibresStayInsideTheDemoHairVolume) {
  const Demo& d = demo();
  const GuideShapes& shapes = demo_shapes();
  const ScalpSamples roots = sample_scalp(d.head, 10000);
  const FibreBinding b = bind_fibres(roots, shapes.roots, d.field);
  FibreOptions o;
  const StrandSetData free = interpolate_fibres(roots, b, shapes, o);
  const StrandSetData kept = interpolate_fibres(roots, b, shapes, o, &d.volume);
  const double before = geom::hair_volume_inside_fraction(d.volume, free);
  const double after = geom::hair_volume_inside_fraction(d.volume, kept);
  EXPECT_GE(after, 0.99);
  EXPECT_GE(after, before);
  // Roots stay where they were sampled.
  for (std::size_t s = 0; s < kept.strand_count(); ++s)
    ASSERT_EQ(kept.root(s), Vec3(roots.positions.row(static_cast<Eigen::Index>(s)).transpose()));
  EXPECT_TRUE(kept.validate().empty());
}

TEST(FibreInterpolation, ClumpFrizzAndLengthOptions) {
  const Demo& d = demo();
  const GuideShapes& shapes = demo_shapes();
  const ScalpSamples roots = sample_scalp(d.head, 500);
  const FibreBinding b = bind_fibres(roots, shapes.roots, d.field);
  const FibreOptions plain;
  const StrandSetData base = interpolate_fibres(roots, b, shapes, plain);

  FibreOptions clump;
  clump.clump = 1.0f;
  const StrandSetData clumped = interpolate_fibres(roots, b, shapes, clump);
  for (std::size_t s = 0; s < roots.size(); ++s) {
    const Vec3 tip = clumped.positions.row(clumped.offsets[s + 1] - 1).transpose();
    const Vec3 guide_tip = shapes.world.row(100 * b.nearest[s] + 99).transpose();
    ASSERT_LT((tip - guide_tip).norm(), 1e-5f);
    ASSERT_EQ(clumped.root(s), base.root(s));
  }

  FibreOptions frizz;
  frizz.frizz = 0.004f;
  const StrandSetData frizzy = interpolate_fibres(roots, b, shapes, frizz);
  double early = 0, late = 0;
  for (std::size_t s = 0; s < roots.size(); ++s) {
    const auto o = base.offsets[s];
    ASSERT_EQ(frizzy.root(s), base.root(s));
    early += (frizzy.positions.row(o + 20) - base.positions.row(o + 20)).norm();
    const float tip = (frizzy.positions.row(o + 99) - base.positions.row(o + 99)).norm();
    late += tip;
    ASSERT_LE(tip, 0.004f * std::sqrt(3.0f) + 1e-6f);
  }
  EXPECT_GT(late, 3 * early);
  EXPECT_GT(late / roots.size(), 0.0005);

  FibreOptions vary;
  vary.length_variation = 0.3f;
  const StrandSetData varied = interpolate_fibres(roots, b, shapes, vary);
  float lo = 10, hi = 0;
  for (std::size_t s = 0; s < roots.size(); ++s) {
    const float ratio = arc_length(varied, s) / arc_length(base, s);
    lo = std::min(lo, ratio);
    hi = std::max(hi, ratio);
  }
  // Shorter fibres are cut from the blended curve; longer ones continue along its last segment,
  // which may be a little longer or shorter than the average one.
  EXPECT_GT(lo, 0.68f);
  EXPECT_LT(hi, 1.4f);
  EXPECT_LT(lo, 0.8f);
  EXPECT_GT(hi, 1.2f);
}

TEST(FibreInterpolation, DeterministicAcrossThreadCountsAndSeeded) {
  const Demo& d = demo();
  const GuideShapes& shapes = demo_shapes();
  const ScalpSamples roots = sample_scalp(d.head, 3000);
  const FibreBinding b = bind_fibres(roots, shapes.roots, d.field);
  FibreOptions o;
  o.clump = 0.3f;
  o.frizz = 0.003f;
  o.length_variation = 0.2f;
  const StrandSetData many = interpolate_fibres(roots, b, shapes, o, &d.volume);
  StrandSetData one;
  FibreBinding b1;
  {
    tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
    b1 = bind_fibres(roots, shapes.roots, d.field);
    one = interpolate_fibres(roots, b1, shapes, o, &d.volume);
  }
  EXPECT_EQ(b1.guides, b.guides);
  EXPECT_EQ(b1.weights, b.weights);
  ASSERT_EQ(many.positions.size(), one.positions.size());
  EXPECT_EQ(std::memcmp(many.positions.data(), one.positions.data(),
                        sizeof(float) * many.positions.size()),
            0);
  o.seed = 2;
  const StrandSetData other = interpolate_fibres(roots, b, shapes, o, &d.volume);
  EXPECT_NE(std::memcmp(many.positions.data(), other.positions.data(),
                        sizeof(float) * many.positions.size()),
            0);
}

TEST(FibreInterpolation, RejectsBadInput) {
  const Demo& d = demo();
  const GuideShapes& shapes = demo_shapes();
  const ScalpSamples roots = sample_scalp(d.head, 50);
  const FibreBinding b = bind_fibres(roots, shapes.roots, d.field);
  FibreOptions o;
  o.points = 50;  // the shapes have 100
  EXPECT_THROW(interpolate_fibres(roots, b, shapes, o), std::invalid_argument);
  o = {};
  o.clump = 2;
  EXPECT_THROW(interpolate_fibres(roots, b, shapes, o), std::invalid_argument);
  o = {};
  o.frizz = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(interpolate_fibres(roots, b, shapes, o), std::invalid_argument);
  o = {};
  o.length_variation = 1;
  EXPECT_THROW(interpolate_fibres(roots, b, shapes, o), std::invalid_argument);
  const ScalpSamples fewer = sample_scalp(d.head, 40);
  EXPECT_THROW(interpolate_fibres(fewer, b, shapes, FibreOptions{}), std::invalid_argument);
  const GuideShapes three = prepare_guides(
      [&] {
        StrandSetData s = d.guides.curves;
        s.offsets.resize(4);
        s.positions.conservativeResize(s.offsets.back(), 3);
        s.root_normals.conservativeResize(3, 3);
        s.colors.resize(0, 3);
        return s;
      }(),
      d.guides.curves.root_normals.topRows(3), d.field, 100);
  EXPECT_THROW(interpolate_fibres(roots, b, three, FibreOptions{}), std::invalid_argument);

  EXPECT_THROW(
      prepare_guides(d.guides.curves, d.guides.curves.root_normals.topRows(3), d.field, 100),
      std::invalid_argument);
  EXPECT_THROW(prepare_guides(StrandSetData{}, PointMatrix(), d.field, 100), std::invalid_argument);
  EXPECT_THROW(prepare_guides(d.guides.curves, d.guides.curves.root_normals, d.field, 1),
               std::invalid_argument);
  PointMatrix zero = d.guides.curves.root_normals;
  zero.row(3).setZero();
  EXPECT_THROW(prepare_guides(d.guides.curves, zero, d.field, 100), std::invalid_argument);
  EXPECT_THROW(bind_fibres(roots, PointMatrix(0, 3), d.field), std::invalid_argument);
  BindingOptions bo;
  bo.neighbours = 5;
  EXPECT_THROW(bind_fibres(roots, shapes.roots, d.field, bo), std::invalid_argument);
  EXPECT_THROW(fit_scalp_frame_field(PointMatrix(0, 3)), std::invalid_argument);
  EXPECT_THROW(fit_scalp_frame_field(shapes.roots, Vec3(0, 1, 0), Vec3(0, 2, 0)),
               std::invalid_argument);
  FibreWeighting w;
  EXPECT_TRUE(parse_fibre_weighting("barycentric", &w));
  EXPECT_EQ(w, FibreWeighting::Barycentric);
  EXPECT_FALSE(parse_fibre_weighting("nearest", &w));
}

}  // namespace
}  // namespace ss::groom
