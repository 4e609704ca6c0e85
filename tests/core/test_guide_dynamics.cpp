// Tests of the guide simulator on strands around a sphere: guide selection, rest without motion,
// segment lengths and pinned roots under a shake, inertia, collisions, determinism across runs
// and thread counts, teleport and reset, the two stored frames, and bad input.
#include "core/dynamics/guide_dynamics.hpp"

#include "core/anim/motion_presets.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace ss::dynamics {
namespace {

using Vec3 = Eigen::Vector3f;
constexpr float kRadius = 0.1f;

// A sphere of kRadius at the origin as a distance grid.
std::shared_ptr<const BodyCollider> sphere() {
  static const auto c = [] {
    auto s = std::make_shared<BodyCollider>();
    const int n = 101;
    s->distance.allocate(Vec3::Constant(-0.2f), 0.004f, n, n, n);
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          s->distance.values[s->distance.index(i, j, k)] =
              s->distance.position(i, j, k).norm() - kRadius;
    return std::shared_ptr<const BodyCollider>(s);
  }();
  return c;
}

// Strands rooted on the upper half of the sphere: straight out along the normal for the first
// centimetre, then outwards and down (never into the sphere); `count` strands of `points`
// points, 5 mm segments.
StrandSetData sphere_hair(int count, int points) {
  std::vector<std::vector<Vec3>> lines;
  for (int s = 0; s < count; ++s) {
    const float golden = 2.39996323f * static_cast<float>(s);
    const float y = 1.0f - 0.8f * (static_cast<float>(s) + 0.5f) / static_cast<float>(count);
    const float r = std::sqrt(1 - y * y);
    const Vec3 n(r * std::cos(golden), y, r * std::sin(golden));
    std::vector<Vec3> line{kRadius * n};
    for (int i = 1; i < points; ++i) {
      const Vec3 dir = i <= 2 ? n : Vec3((n + Vec3(0, -0.5f, 0)).normalized());
      line.push_back(line.back() + 0.005f * dir);
    }
    lines.push_back(line);
  }
  StrandSetData set = StrandSetData::from_polylines(lines);
  return set;
}

double max_length_error(const PointMatrix& p, const StrandSetData& rest) {
  double worst = 0;
  for (std::size_t s = 0; s < rest.strand_count(); ++s)
    for (std::uint32_t i = rest.offsets[s] + 1; i < rest.offsets[s + 1]; ++i) {
      const double l0 = (rest.positions.row(i) - rest.positions.row(i - 1)).norm();
      if (l0 < 1e-9) continue;
      worst = std::max(worst, std::abs((p.row(i) - p.row(i - 1)).norm() - l0) / l0);
    }
  return worst;
}

PoseTrackData shake(std::size_t frames) {
  anim::MotionPresetParams p = anim::motion_preset_params(anim::MotionPreset::Shake);
  p.frames = frames;
  p.pivot = Vec3(0, -0.12f, 0);
  return anim::make_motion_track(p);
}

void run(GuideSimulator& sim, const PoseTrackData& track) {
  sim.reset(anim::sample_pose(track, 0));
  for (std::size_t f = 1; f < track.frame_count(); ++f)
    sim.step(anim::sample_pose(track, static_cast<double>(f)), 1.0 / track.frames_per_second);
}

TEST(GuideDynamics, SelectsWellSpreadGuides) {
  StrandSetData hair = sphere_hair(400, 10);
  const std::vector<std::uint32_t> g = select_guides(hair, 40);
  ASSERT_EQ(g.size(), 40u);
  EXPECT_EQ(g[0], 0u);  // the highest root
  EXPECT_EQ(select_guides(hair, 40), g);
  float closest = 1;
  for (std::size_t a = 0; a < g.size(); ++a)
    for (std::size_t b = a + 1; b < g.size(); ++b)
      closest = std::min(closest, (hair.root(g[a]) - hair.root(g[b])).norm());
  // 40 points on 0.9 of a hemisphere of radius 0.1 m: farthest-point spacing is near the
  // packing distance (about 3 cm); a random pick would put some pairs far closer.
  EXPECT_GT(closest, 0.02f);
  EXPECT_EQ(select_guides(hair, 5000).size(), 400u);
  // Strands of one point are never guides.
  const StrandSetData singles =
      StrandSetData::from_polylines({{Vec3(0, 1, 0)}, {Vec3(0, 0, 0), Vec3(0, -0.1f, 0)}});
  EXPECT_EQ(select_guides(singles, 10), std::vector<std::uint32_t>{1});
  StrandSetData broken = hair;
  broken.positions(5, 1) = std::nanf("");
  EXPECT_THROW(select_guides(broken, 4), std::invalid_argument);
}

TEST(GuideDynamics, StaysAtRestWhenNothingMoves) {
  const StrandSetData hair = sphere_hair(60, 30);
  GuideSimulator sim(hair, DynamicsParams{}, sphere());
  for (int f = 0; f < 90; ++f) sim.step({}, 1.0 / 30);
  EXPECT_LT((sim.positions() - hair.positions).cwiseAbs().maxCoeff(), 1e-5f);
  // With all of gravity acting the groom sags, keeping its lengths.
  DynamicsParams p;
  p.groom_holds_gravity = false;
  GuideSimulator sag(hair, p, sphere());
  for (int f = 0; f < 30; ++f) sag.step({}, 1.0 / 30);
  const std::uint32_t tip = hair.offsets[30] - 1;
  EXPECT_LT(sag.positions()(tip, 1), hair.positions(tip, 1) - 0.005f);
  EXPECT_LT(max_length_error(sag.positions(), hair), 1e-5);
}

TEST(GuideDynamics, ShakeKeepsSegmentLengthsAndPinsTheRoots) {
  const StrandSetData hair = sphere_hair(60, 30);
  GuideSimulator sim(hair, DynamicsParams{}, sphere());
  const PoseTrackData track = shake(60);
  sim.reset();
  double worst = 0, moved = 0;
  for (std::size_t f = 1; f < track.frame_count(); ++f) {
    sim.step(anim::sample_pose(track, static_cast<double>(f)), 1.0 / 30);
    worst = std::max(worst, max_length_error(sim.positions(), hair));
    moved = std::max(moved,
                     static_cast<double>((sim.positions() - hair.positions).cwiseAbs().maxCoeff()));
    for (std::size_t s = 0; s < hair.strand_count(); ++s)
      for (std::uint32_t i = hair.offsets[s]; i < hair.offsets[s] + 2;
           ++i)  // root and first segment
        ASSERT_EQ(std::memcmp(sim.positions().row(i).data(), hair.positions.row(i).data(), 12), 0);
  }
  EXPECT_LT(worst, 1e-3);  // the brief: below 0.1 %; in fact at float precision
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(moved, 0.01);  // the hair did swing relative to the head
  // World roots are the rest roots moved by the pose, bit for bit.
  const PointMatrix w = sim.world_positions();
  const Eigen::Matrix3f R = sim.pose().matrix();
  for (std::size_t s = 0; s < hair.strand_count(); ++s) {
    const Vec3 want = anim::transform_point(R, sim.pose().translation, hair.root(s));
    EXPECT_EQ(std::memcmp(w.row(hair.offsets[s]).data(), want.data(), 12), 0);
  }
}

TEST(GuideDynamics, HairLagsBehindAnAcceleratingHead) {
  const StrandSetData hair = sphere_hair(30, 30);
  GuideSimulator sim(hair, DynamicsParams{}, nullptr);
  anim::RigidPose pose;
  for (int f = 1; f <= 6; ++f) {  // 0.5 m/s^2 ... sideways along +x
    pose.translation.x() = 0.01f * static_cast<float>(f * f);
    sim.step(pose, 1.0 / 30);
  }
  // In the head's frame the tips have moved towards -x.
  double mean = 0;
  for (std::size_t s = 0; s < hair.strand_count(); ++s) {
    const std::uint32_t tip = hair.offsets[s + 1] - 1;
    mean += sim.positions()(tip, 0) - hair.positions(tip, 0);
  }
  EXPECT_LT(mean / static_cast<double>(hair.strand_count()), -0.002);
}

TEST(GuideDynamics, PointsStayOutOfTheBody) {
  // Strands lying 2 mm above the sphere along meridians, pressed on by all of gravity and a nod.
  std::vector<std::vector<Vec3>> lines;
  for (int s = 0; s < 24; ++s) {
    const float phi = 6.2831853f * static_cast<float>(s) / 24;
    std::vector<Vec3> line;
    for (int i = 0; i < 40; ++i) {
      const float theta = 0.3f + 0.05f * static_cast<float>(i);
      line.push_back((kRadius + (i == 0 ? 0.0f : 0.002f)) * Vec3(std::sin(theta) * std::cos(phi),
                                                                 std::cos(theta),
                                                                 std::sin(theta) * std::sin(phi)));
    }
    lines.push_back(line);
  }
  const StrandSetData hair = StrandSetData::from_polylines(lines);
  DynamicsParams p;
  p.groom_holds_gravity = false;
  p.global_shape = {0, 0, 1};
  GuideSimulator sim(hair, p, sphere());
  anim::MotionPresetParams nod = anim::motion_preset_params(anim::MotionPreset::Nod);
  nod.frames = 60;
  nod.amplitude = 0.6f;
  nod.pivot = Vec3(0, -0.1f, 0);
  const PoseTrackData track = anim::make_motion_track(nod);
  float deepest = 0;
  sim.reset();
  for (std::size_t f = 1; f < track.frame_count(); ++f) {
    sim.step(anim::sample_pose(track, static_cast<double>(f)), 1.0 / 30);
    for (std::size_t s = 0; s < hair.strand_count(); ++s)
      for (std::uint32_t i = hair.offsets[s] + 1; i < hair.offsets[s + 1]; ++i)
        deepest = std::min(deepest, sphere()->signed_distance(sim.positions().row(i).transpose()));
  }
  EXPECT_GT(deepest, -5e-4f);
  // Without the collider the same hair sinks into the sphere.
  GuideSimulator free(hair, p, nullptr);
  run(free, track);
  float free_deepest = 0;
  for (Eigen::Index i = 0; i < free.positions().rows(); ++i)
    free_deepest =
        std::min(free_deepest, sphere()->signed_distance(free.positions().row(i).transpose()));
  EXPECT_LT(free_deepest, -0.005f);
}

TEST(GuideDynamics, IdenticalForIdenticalRunsAndAnyThreadCount) {
  const StrandSetData hair = sphere_hair(90, 25);
  const PoseTrackData track = shake(40);
  PointMatrix first;
  for (int threads : {1, 2, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    GuideSimulator sim(hair, DynamicsParams{}, sphere());
    run(sim, track);
    if (first.size() == 0) {
      first = sim.positions();
      continue;
    }
    ASSERT_EQ(sim.positions().rows(), first.rows());
    EXPECT_EQ(std::memcmp(sim.positions().data(), first.data(), sizeof(float) * first.size()), 0)
        << threads << " threads";
  }
}

TEST(GuideDynamics, EveryInstructionSetAgreesExactly) {
  const StrandSetData hair = sphere_hair(90, 25);
  const PoseTrackData track = shake(30);
  GuideSimulator best(hair, DynamicsParams{}, sphere());
  run(best, track);
  for (SimdLevel level : {SimdLevel::Sse2, SimdLevel::Avx2}) {
    DynamicsParams lower;
    lower.simd = level;
    GuideSimulator a(hair, lower, sphere());
    run(a, track);
    EXPECT_EQ(std::memcmp(a.positions().data(), best.positions().data(),
                          sizeof(float) * static_cast<std::size_t>(a.positions().size())),
              0)
        << "level " << static_cast<int>(level);
  }
}

TEST(GuideDynamics, KeepsTheTwoLastFramesTeleportsAndResets) {
  const StrandSetData hair = sphere_hair(20, 20);
  GuideSimulator sim(hair, DynamicsParams{}, sphere());
  const PoseTrackData track = shake(20);
  run(sim, track);
  const PointMatrix before = sim.positions();
  const anim::RigidPose last = sim.pose();
  EXPECT_FALSE(sim.step(anim::sample_pose(track, 19.0), 1.0 / 30));
  EXPECT_EQ(sim.previous_positions(), before);
  EXPECT_EQ(sim.previous_pose().rotation.coeffs(), last.rotation.coeffs());
  // A jump of a metre teleports: the shape relative to the head is kept, nothing swings.
  anim::RigidPose far = sim.pose();
  far.translation += Vec3(1, 0, 0);
  const PointMatrix kept = sim.positions();
  EXPECT_TRUE(sim.step(far, 1.0 / 30));
  EXPECT_EQ(sim.positions(), kept);
  EXPECT_EQ(sim.pose().translation, far.translation);
  // So does a half turn.
  anim::RigidPose turned = far;
  turned.rotation = Eigen::Quaternionf(Eigen::AngleAxisf(3.0f, Vec3::UnitY())) * far.rotation;
  EXPECT_TRUE(sim.step(turned, 1.0 / 30));
  sim.reset();
  EXPECT_EQ(sim.positions(), hair.positions);
  sim.step({}, 1.0 / 30);
  EXPECT_LT((sim.positions() - hair.positions).cwiseAbs().maxCoeff(), 1e-6f);
}

TEST(GuideDynamics, SpeedIsClamped) {
  const StrandSetData hair = sphere_hair(10, 20);
  DynamicsParams p;
  p.groom_holds_gravity = false;
  p.gravity = Vec3(0, -1000, 0);  // would drop a tip half a metre in a frame
  p.global_shape = {0, 0, 1};
  p.local_shape = {0, 0, 1};
  p.max_speed = 0.3f;
  GuideSimulator sim(hair, p, nullptr);
  sim.step({}, 1.0 / 30);
  for (std::size_t s = 0; s < hair.strand_count(); ++s) {
    const std::uint32_t tip = hair.offsets[s + 1] - 1;
    // Each substep moves a point by at most max_speed dt before the length sweep pulls it back.
    EXPECT_LT((sim.positions().row(tip) - hair.positions.row(tip)).norm(), 2 * 0.3f / 30);
  }
  p.max_speed = 100;
  GuideSimulator fast(hair, p, nullptr);
  fast.step({}, 1.0 / 30);
  const std::uint32_t tip = hair.offsets[1] - 1;
  EXPECT_GT((fast.positions().row(tip) - hair.positions.row(tip)).norm(), 0.03f);
}

TEST(GuideDynamics, RepairsOddStrandsAndRejectsBadInput) {
  // A strand with a zero-length segment, a strand of one point and an ordinary one.
  const StrandSetData odd = StrandSetData::from_polylines(
      {{Vec3(0, kRadius, 0), Vec3(0, kRadius + 0.005f, 0), Vec3(0, kRadius + 0.005f, 0),
        Vec3(0.004f, kRadius + 0.008f, 0)},
       {Vec3(kRadius, 0, 0)},
       {Vec3(0, 0, kRadius), Vec3(0, 0, kRadius + 0.01f), Vec3(0, -0.01f, kRadius + 0.015f)}});
  GuideSimulator sim(odd, DynamicsParams{}, sphere());
  ASSERT_EQ(sim.warnings().size(), 2u);
  EXPECT_NE(sim.warnings()[0].find("1 zero-length guide segments"), std::string::npos);
  EXPECT_NE(sim.warnings()[1].find("1 guides of one point"), std::string::npos);
  run(sim, shake(30));
  EXPECT_TRUE(sim.positions().allFinite());
  EXPECT_EQ(sim.positions().row(2), sim.positions().row(1));  // still zero length
  EXPECT_EQ(sim.positions().row(4), odd.positions.row(4));    // the single point stays put

  DynamicsParams bad;
  bad.substeps = 0;
  EXPECT_THROW(GuideSimulator(odd, bad), std::invalid_argument);
  bad = {};
  bad.local_shape.root = std::nanf("");
  EXPECT_THROW(GuideSimulator(odd, bad), std::invalid_argument);
  bad = {};
  bad.friction = 2;
  EXPECT_THROW(GuideSimulator(odd, bad), std::invalid_argument);
  EXPECT_EQ(check_dynamics_params(DynamicsParams{}), "");
  EXPECT_THROW(GuideSimulator(StrandSetData{}), std::invalid_argument);
  StrandSetData nan = odd;
  nan.positions(3, 0) = std::nanf("");
  EXPECT_THROW(GuideSimulator{nan}, std::invalid_argument);
  EXPECT_THROW(sim.step({}, 0.0), std::invalid_argument);
  EXPECT_THROW(sim.step({}, std::nan("")), std::invalid_argument);
  anim::RigidPose nan_pose;
  nan_pose.translation.y() = std::nanf("");
  EXPECT_THROW(sim.step(nan_pose, 1.0 / 30), std::invalid_argument);
  // Infinite stiffness pins the hair to its rest shape.
  DynamicsParams rigid;
  rigid.global_shape = {std::numeric_limits<float>::infinity(),
                        std::numeric_limits<float>::infinity(), 1};
  DynamicsParams mixed;
  mixed.global_shape = {std::numeric_limits<float>::infinity(), 1, 1};
  EXPECT_THROW(GuideSimulator(odd, mixed), std::invalid_argument);
  GuideSimulator stiff(odd, rigid, nullptr);
  run(stiff, shake(20));
  EXPECT_LT((stiff.positions() - odd.positions).cwiseAbs().maxCoeff(), 1e-6f);
}

}  // namespace
}  // namespace ss::dynamics
