// Tests of the strands that follow the guides: the rest groom reproduced, rigid motion carried
// exactly, guides reproduced by their own strands and by strands that coincide with them, roots
// on the rigidly moved scalp bit for bit, lengths kept under bending, the k = 4 inverse squared
// weights, strands of other point counts, stand-in root normals, collisions and bad input.
#include "core/dynamics/follow_strands.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>

namespace ss::dynamics {
namespace {

using Vec3 = Eigen::Vector3f;

// Wavy strands on the upper half of a unit-ish sphere (radius 0.1 m), each its own shape.
StrandSetData wavy_hair(int count, int points, bool normals = true) {
  std::vector<std::vector<Vec3>> lines;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0, 1);
  for (int s = 0; s < count; ++s) {
    const float y = 1.0f - 0.8f * u(rng);
    const float phi = 6.2831853f * u(rng);
    const float r = std::sqrt(1 - y * y);
    const Vec3 n(r * std::cos(phi), y, r * std::sin(phi));
    const Vec3 side = n.cross(Vec3::UnitY()).normalized();
    const float phase = 6.28f * u(rng);
    std::vector<Vec3> line{0.1f * n};
    for (int i = 1; i < points; ++i) {
      const float t = static_cast<float>(i);
      const Vec3 dir =
          (n + 0.6f * std::sin(0.7f * t + phase) * side + Vec3(0, -0.5f, 0)).normalized();
      line.push_back(line.back() + 0.004f * dir);
    }
    lines.push_back(line);
  }
  StrandSetData set = StrandSetData::from_polylines(lines);
  if (normals) {
    set.root_normals.resize(count, 3);
    for (int s = 0; s < count; ++s) set.root_normals.row(s) = set.root(s).normalized().transpose();
  }
  return set;
}

std::vector<std::uint32_t> every(int step, int count) {
  std::vector<std::uint32_t> g;
  for (int s = 0; s < count; s += step) g.push_back(static_cast<std::uint32_t>(s));
  return g;
}

float max_diff(const PointMatrix& a, const PointMatrix& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

// Guides bent about their roots: point k turned by angle * k / (n - 1) about the root's
// tangent, a different bend at every point (in head coordinates).
PointMatrix bent(const StrandSetData& guides, float angle) {
  PointMatrix out = guides.positions;
  for (std::size_t g = 0; g < guides.strand_count(); ++g) {
    const std::uint32_t b = guides.offsets[g], n = guides.strand_size(g);
    const Vec3 root = guides.root(g);
    const Vec3 axis = root.cross(Vec3::UnitY()).normalized();
    Vec3 prev = root;
    for (std::uint32_t k = 1; k < n; ++k) {
      const Eigen::AngleAxisf turn(angle * static_cast<float>(k) / static_cast<float>(n - 1), axis);
      const Vec3 seg = guides.positions.row(b + k) - guides.positions.row(b + k - 1);
      prev = prev + turn * seg;
      out.row(b + k) = prev.transpose();
    }
  }
  return out;
}

double max_length_error(const StrandSetData& now, const StrandSetData& rest) {
  double worst = 0;
  for (std::size_t s = 0; s < rest.strand_count(); ++s)
    for (std::uint32_t i = rest.offsets[s] + 1; i < rest.offsets[s + 1]; ++i) {
      const double l0 = (rest.positions.row(i) - rest.positions.row(i - 1)).norm();
      if (l0 < 1e-9) continue;
      worst = std::max(
          worst, std::abs((now.positions.row(i) - now.positions.row(i - 1)).norm() - l0) / l0);
    }
  return worst;
}

TEST(FollowStrands, RestIsReproducedAndRigidMotionCarriedExactly) {
  const StrandSetData hair = wavy_hair(300, 40);
  StrandFollower f(hair, every(10, 300));
  EXPECT_EQ(f.guide_count(), 30u);
  EXPECT_TRUE(f.warnings().empty());
  f.update_guides(f.guide_rest().positions);
  StrandSetData out;
  f.interpolate(out);
  EXPECT_EQ(out.offsets, hair.offsets);
  EXPECT_LT(max_diff(out.positions, hair.positions), 1e-6f);
  // The head turns and moves; the guides have not moved relative to it.
  anim::RigidPose pose;
  pose.rotation = Eigen::Quaternionf(Eigen::AngleAxisf(0.7f, Vec3(1, 2, 0.5f).normalized()));
  pose.translation = Vec3(0.1f, -0.2f, 0.05f);
  f.set_pose(pose);
  f.interpolate(out);
  const Eigen::Matrix3f R = pose.matrix();
  for (std::size_t s = 0; s < hair.strand_count(); ++s) {
    const Vec3 root = anim::transform_point(R, pose.translation, hair.root(s));
    ASSERT_EQ(std::memcmp(out.positions.row(hair.offsets[s]).data(), root.data(), 12), 0) << s;
  }
  PointMatrix rigid(hair.positions.rows(), 3);
  for (Eigen::Index i = 0; i < rigid.rows(); ++i)
    rigid.row(i) = pose.apply(hair.positions.row(i).transpose()).transpose();
  EXPECT_LT(max_diff(out.positions, rigid), 2e-6f);
  EXPECT_LT((out.root_normals.row(7).transpose() - R * hair.root_normals.row(7).transpose()).norm(),
            1e-6f);
}

TEST(FollowStrands, GuidesAndStrandsOnThemFollowTheGuidesExactly) {
  StrandSetData hair = wavy_hair(200, 30);
  // Strand 1 is a copy of strand 0 (a guide) that is not itself a guide.
  hair.positions.middleRows(hair.offsets[1], 30) = hair.positions.middleRows(0, 30);
  hair.root_normals.row(1) = hair.root_normals.row(0);
  std::vector<std::uint32_t> guides = every(10, 200);
  StrandFollower f(hair, guides);
  EXPECT_EQ(f.strand_weights(1)[0], 1.0f);
  EXPECT_EQ(f.strand_guides(1)[0], 0u);
  const PointMatrix now = bent(f.guide_rest(), 0.8f);
  f.update_guides(now);
  StrandSetData out;
  f.interpolate(out);
  for (std::size_t g = 0; g < guides.size(); ++g) {
    const std::uint32_t s = guides[g];
    ASSERT_EQ(std::memcmp(out.positions.row(hair.offsets[s]).data(),
                          now.row(f.guide_rest().offsets[g]).data(), 12 * 30),
              0)
        << g;
  }
  EXPECT_LT(max_diff(out.positions.middleRows(hair.offsets[1], 30), now.middleRows(0, 30)), 2e-6f);
  // Every strand keeps its segment lengths and its root.
  EXPECT_LT(max_length_error(out, hair), 1e-5);
  for (std::size_t s = 0; s < hair.strand_count(); ++s)
    ASSERT_EQ(out.positions.row(hair.offsets[s]), hair.positions.row(hair.offsets[s]));
  // ... and bends like its guides: tips move by a comparable amount.
  double guide_move = 0, strand_move = 0;
  for (std::size_t s = 0; s < hair.strand_count(); ++s) {
    const double m =
        (out.positions.row(hair.offsets[s + 1] - 1) - hair.positions.row(hair.offsets[s + 1] - 1))
            .norm();
    (std::find(guides.begin(), guides.end(), s) != guides.end() ? guide_move : strand_move) += m;
  }
  guide_move /= static_cast<double>(guides.size());
  strand_move /= static_cast<double>(hair.strand_count() - guides.size());
  EXPECT_GT(strand_move, 0.7 * guide_move);
  EXPECT_LT(strand_move, 1.3 * guide_move);
}

TEST(FollowStrands, EveryInstructionSetAgrees) {
  const StrandSetData hair = wavy_hair(200, 37);
  for (SimdLevel level : {SimdLevel::Sse2, SimdLevel::Avx2})
    for (bool collide : {false, true}) {
      FollowOptions lower;
      lower.simd = level;
      lower.collide = collide;
      FollowOptions best;
      best.collide = collide;
      StrandFollower a(hair, every(9, 200), lower), b(hair, every(9, 200), best);
      const PointMatrix now = bent(a.guide_rest(), 0.6f);
      anim::RigidPose pose;
      pose.rotation = Eigen::Quaternionf(Eigen::AngleAxisf(0.4f, Vec3::UnitY()));
      StrandSetData oa, ob;
      for (StrandFollower* f : {&a, &b}) {
        f->set_pose(pose);
        f->update_guides(now);
      }
      a.interpolate(oa);
      b.interpolate(ob);
      EXPECT_LT(max_diff(oa.positions, ob.positions), 1e-6f)
          << "level " << static_cast<int>(level) << (collide ? ", collide" : "");
    }
}

TEST(FollowStrands, FourNearestGuidesWithInverseSquaredWeights) {
  const StrandSetData hair = wavy_hair(150, 10);
  const std::vector<std::uint32_t> guides = every(7, 150);
  StrandFollower f(hair, guides);
  for (std::size_t s : {3u, 40u, 101u}) {
    const auto& nb = f.strand_guides(s);
    const auto& w = f.strand_weights(s);
    float sum = 0;
    for (int i = 0; i < 4; ++i) sum += w[i];
    EXPECT_NEAR(sum, 1.0f, 1e-6f);
    std::vector<float> d(guides.size());
    for (std::size_t g = 0; g < guides.size(); ++g)
      d[g] = (hair.root(guides[g]) - hair.root(s)).norm();
    std::vector<float> sorted = d;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(d[nb[i]], sorted[static_cast<std::size_t>(i)]);
    for (int i = 1; i < 4; ++i)
      EXPECT_NEAR(w[i] / w[0], (d[nb[0]] * d[nb[0]]) / (d[nb[i]] * d[nb[i]]), 1e-4f);
  }
  FollowOptions two;
  two.neighbours = 2;
  StrandFollower g(hair, guides, two);
  EXPECT_EQ(g.strand_weights(3)[2], 0.0f);
}

TEST(FollowStrands, OtherPointCountsOneAndNoRootNormals) {
  // Guides of 20 points, a strand of 50 and one of 1; no root normals at all.
  StrandSetData guides_only = wavy_hair(40, 20, false);
  std::vector<std::vector<Vec3>> lines;
  for (std::size_t s = 0; s < 40; ++s) {
    std::vector<Vec3> l;
    for (std::uint32_t k = 0; k < 20; ++k)
      l.push_back(guides_only.positions.row(guides_only.offsets[s] + k).transpose());
    lines.push_back(l);
  }
  std::vector<Vec3> fine{guides_only.root(5) + Vec3(0.001f, 0, 0)};
  for (int k = 1; k < 50; ++k) fine.push_back(fine.back() + Vec3(0, -0.0015f, 0.0005f));
  lines.push_back(fine);
  lines.push_back({guides_only.root(9) + Vec3(0, 0.001f, 0)});
  const StrandSetData hair = StrandSetData::from_polylines(lines);
  StrandFollower f(hair, every(1, 40));
  ASSERT_EQ(f.warnings().size(), 1u);
  EXPECT_NE(f.warnings()[0].find("no root normal (no scalp)"), std::string::npos)
      << f.warnings()[0];
  f.update_guides(bent(f.guide_rest(), 0.5f));
  anim::RigidPose pose;
  pose.translation = Vec3(0, 0.3f, 0);
  f.set_pose(pose);
  StrandSetData out;
  f.interpolate(out);
  EXPECT_TRUE(out.positions.allFinite());
  EXPECT_LT(max_length_error(out, hair), 5e-5);  // 1.5 mm segments, float positions
  EXPECT_EQ(out.positions.row(hair.offsets[41]),
            (hair.positions.row(hair.offsets[41]) + pose.translation.transpose()));
  const std::uint32_t tip = hair.offsets[41] - 1;
  EXPECT_GT(
      (out.positions.row(tip) - hair.positions.row(tip) - pose.translation.transpose()).norm(),
      0.002f);
}

TEST(FollowStrands, CollisionsPushStrandsOut) {
  // A sphere of 0.1 m; strands lying just above it; guides bent into it.
  auto sphere = std::make_shared<BodyCollider>();
  sphere->distance.allocate(Vec3::Constant(-0.2f), 0.004f, 101, 101, 101);
  for (int k = 0; k < 101; ++k)
    for (int j = 0; j < 101; ++j)
      for (int i = 0; i < 101; ++i)
        sphere->distance.values[sphere->distance.index(i, j, k)] =
            sphere->distance.position(i, j, k).norm() - 0.1f;
  std::vector<std::vector<Vec3>> lines;
  for (int s = 0; s < 60; ++s) {
    const float phi = 6.2831853f * static_cast<float>(s) / 60;
    std::vector<Vec3> line;
    for (int i = 0; i < 30; ++i) {
      const float theta = 0.2f + 0.04f * static_cast<float>(i);
      const float r = i == 0 ? 0.1f : 0.102f;
      line.push_back(r * Vec3(std::sin(theta) * std::cos(phi), std::cos(theta),
                              std::sin(theta) * std::sin(phi)));
    }
    lines.push_back(line);
  }
  const StrandSetData hair = StrandSetData::from_polylines(lines);
  FollowOptions o;
  o.collide = true;
  StrandFollower with(hair, every(3, 60), o, sphere);
  StrandFollower without(hair, every(3, 60), FollowOptions{}, sphere);
  // Bend every guide towards the sphere's centre.
  PointMatrix now = with.guide_rest().positions;
  const StrandSetData& gr = with.guide_rest();
  for (std::size_t g = 0; g < gr.strand_count(); ++g) {
    const Vec3 root = gr.root(g);
    const Vec3 axis = root.cross(Vec3::UnitY()).normalized();
    Vec3 prev = root;
    for (std::uint32_t k = 1; k < gr.strand_size(g); ++k) {
      const Vec3 seg =
          gr.positions.row(gr.offsets[g] + k) - gr.positions.row(gr.offsets[g] + k - 1);
      prev += Eigen::AngleAxisf(-0.25f, axis) * seg;  // curls the strand into the sphere
      now.row(gr.offsets[g] + k) = prev.transpose();
    }
  }
  StrandSetData a, b;
  with.update_guides(now);
  with.interpolate(a);
  without.update_guides(now);
  without.interpolate(b);
  float deepest_with = 0, deepest_without = 0;
  for (std::size_t s = 0; s < hair.strand_count(); ++s) {
    if (s % 3 == 0) continue;  // guides are the caller's business
    for (std::uint32_t i = hair.offsets[s] + 1; i < hair.offsets[s + 1]; ++i) {
      deepest_with =
          std::min(deepest_with, sphere->signed_distance(a.positions.row(i).transpose()));
      deepest_without =
          std::min(deepest_without, sphere->signed_distance(b.positions.row(i).transpose()));
    }
  }
  EXPECT_LT(deepest_without, -0.005f);
  EXPECT_GT(deepest_with, -0.001f);
  EXPECT_LT(max_length_error(a, hair), 1e-4);
}

TEST(FollowStrands, BadInput) {
  const StrandSetData hair = wavy_hair(20, 5);
  EXPECT_THROW(StrandFollower(hair, {}), std::invalid_argument);
  EXPECT_THROW(StrandFollower(hair, {25}), std::invalid_argument);
  EXPECT_THROW(StrandFollower(hair, {3, 3}), std::invalid_argument);
  FollowOptions o;
  o.neighbours = 5;
  EXPECT_THROW(StrandFollower(hair, {1}, o), std::invalid_argument);
  EXPECT_THROW(StrandFollower(StrandSetData{}, {0}), std::invalid_argument);
  StrandFollower f(hair, {0, 5});
  EXPECT_THROW(f.update_guides(PointMatrix::Zero(3, 3)), std::invalid_argument);
  anim::RigidPose nan;
  nan.rotation.x() = std::nanf("");
  EXPECT_THROW(f.set_pose(nan), std::invalid_argument);
}

}  // namespace
}  // namespace ss::dynamics
