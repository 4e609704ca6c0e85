// Tests of the animated demo hairstyle: a shake keeps segment lengths (< 0.1 %), roots on the
// scalp exactly and every point out of the bust's distance field (within 1 mm); runs are
// identical across repetitions and thread counts; tracks shorter than the bake hold their last
// pose; strand sets with nothing to simulate are refused.
#include "core/dynamics/hair_animation.hpp"

#include "core/anim/motion_presets.hpp"
#include "core/synthetic/hairstyle.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstring>
#include <stdexcept>

namespace ss::dynamics {
namespace {

struct Demo {
  StrandSetData hair;
  std::shared_ptr<const BodyCollider> collider;
  Demo() {
    const MeshData head = synthetic::make_head_bust();
    synthetic::HairParams p = synthetic::hair_params(synthetic::HairPreset::Wavy);
    p.strands = 3000;
    p.points_per_strand = 60;
    hair = synthetic::grow_hairstyle(head, p);
    Eigen::Vector3f lo, hi;
    strand_reach_box(hair, &lo, &hi);
    collider = std::make_shared<BodyCollider>(collider_from_shape(synthetic::HeadShape(), lo, hi));
  }
};

const Demo& demo() {
  static const Demo d;
  return d;
}

HairAnimationOptions options() {
  HairAnimationOptions o;
  o.guide_count = 300;
  o.follow.collide = true;
  return o;
}

PoseTrackData shake(std::size_t frames) {
  anim::MotionPresetParams p = anim::motion_preset_params(anim::MotionPreset::Shake);
  p.frames = frames;
  return anim::make_motion_track(p);
}

TEST(HairAnimation, ShakeKeepsLengthsRootsAndStaysOutOfTheBust) {
  const Demo& d = demo();
  HairAnimation anim(d.hair, d.collider, options());
  EXPECT_EQ(anim.simulator().guide_count(), 300u);
  EXPECT_EQ(anim.follower().strand_count(), 3000u);
  FrameMeasures all;
  double moved = 0;
  StageTimes sum;
  animate_track(anim, shake(45), 45, [&](std::size_t f, const HairAnimation& a) {
    const FrameMeasures m = a.measure();
    all.merge(m);
    if (f > 0) sum += a.last_times();
    // Relative to the rigidly carried rest groom, the hair swings.
    const Eigen::Matrix3f R = a.pose().matrix();
    for (std::size_t s = 0; s < d.hair.strand_count(); s += 97) {
      const std::uint32_t tip = d.hair.offsets[s + 1] - 1;
      const Eigen::Vector3f rigid =
          anim::transform_point(R, a.pose().translation, d.hair.positions.row(tip).transpose());
      moved = std::max(
          moved, static_cast<double>((a.strands().positions.row(tip).transpose() - rigid).norm()));
    }
  });
  EXPECT_LT(all.max_segment_length_error, 1e-3);
  EXPECT_EQ(all.max_root_error_m, 0.0);
  EXPECT_LE(all.max_penetration_m, 1e-3);
  EXPECT_GT(moved, 0.02);
  EXPECT_GT(sum.follow_ms, 0.0);
  EXPECT_GT(sum.guide_sim_ms, 0.0);
  EXPECT_GT(sum.collisions_ms, 0.0);
  EXPECT_GE(sum.root_transform_ms, 0.0);
}

TEST(HairAnimation, IdenticalRunsAndThreadCounts) {
  const Demo& d = demo();
  PointMatrix first;
  for (int threads : {2, 1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    HairAnimation anim(d.hair, d.collider, options());
    animate_track(anim, shake(12), 12, nullptr);
    const PointMatrix& p = anim.strands().positions;
    if (first.size() == 0) {
      first = p;
      continue;
    }
    ASSERT_EQ(p.rows(), first.rows());
    EXPECT_EQ(std::memcmp(p.data(), first.data(), sizeof(float) * first.size()), 0) << threads;
  }
}

TEST(HairAnimation, StartsStillAndHoldsTheLastPose) {
  const Demo& d = demo();
  HairAnimationOptions o = options();
  o.settle_seconds = 0;
  HairAnimation anim(d.hair, d.collider, o);
  // Frame 0 at the identity without settling is the groom itself.
  EXPECT_LT((anim.strands().positions - d.hair.positions).cwiseAbs().maxCoeff(), 1e-6f);
  PoseTrackData two = shake(30);
  two.rotations.resize(2);
  two.translations.resize(2);
  std::vector<anim::RigidPose> poses;
  animate_track(anim, two, 5,
                [&](std::size_t, const HairAnimation& a) { poses.push_back(a.pose()); });
  ASSERT_EQ(poses.size(), 5u);
  for (std::size_t f = 2; f < 5; ++f)
    EXPECT_EQ(poses[f].rotation.coeffs(), two.rotations[1].coeffs());
  EXPECT_THROW(animate_track(anim, PoseTrackData{}, 3, nullptr), std::invalid_argument);
  EXPECT_THROW(animate_track(anim, two, 0, nullptr), std::invalid_argument);
}

TEST(HairAnimation, RefusesWhatCannotBeAnimated) {
  const StrandSetData singles =
      StrandSetData::from_polylines({{Eigen::Vector3f(0, 0.1f, 0)}, {Eigen::Vector3f(0.1f, 0, 0)}});
  EXPECT_THROW(HairAnimation(singles, nullptr), std::invalid_argument);
  EXPECT_THROW(HairAnimation(StrandSetData{}, nullptr), std::invalid_argument);
  HairAnimationOptions o;
  o.guide_count = 0;
  EXPECT_THROW(HairAnimation(demo().hair, nullptr, o), std::invalid_argument);
  o = {};
  o.settle_seconds = -1;
  EXPECT_THROW(HairAnimation(demo().hair, nullptr, o), std::invalid_argument);
  // A hairstyle without root normals (no scalp) is animated with stand-ins, and says so.
  StrandSetData bare = demo().hair;
  bare.root_normals.resize(0, 3);
  HairAnimationOptions small;
  small.guide_count = 50;
  small.settle_seconds = 0;
  HairAnimation anim(bare, nullptr, small);
  ASSERT_FALSE(anim.warnings().empty());
  EXPECT_NE(anim.warnings().back().find("no root normal"), std::string::npos);
  EXPECT_THROW(measure_frame(bare, StrandSetData{}, {}, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace ss::dynamics
