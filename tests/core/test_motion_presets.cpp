// Tests of the procedural head motions: names, a still start at the identity, the pivot kept
// fixed, the amplitudes reached, sampling between frames and bad parameters.
#include "core/anim/motion_presets.hpp"

#include "core/anim/rigid_pose.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace ss::anim {
namespace {

TEST(MotionPresets, NamesRoundTrip) {
  for (MotionPreset p :
       {MotionPreset::Nod, MotionPreset::Shake, MotionPreset::Turn, MotionPreset::Walk}) {
    MotionPreset q = MotionPreset::Shake;
    EXPECT_TRUE(parse_motion_preset(motion_preset_name(p), &q));
    EXPECT_EQ(q, p);
  }
  MotionPreset q = MotionPreset::Turn;
  EXPECT_FALSE(parse_motion_preset("spin", &q));
  EXPECT_EQ(q, MotionPreset::Turn);
}

TEST(MotionPresets, StartStillAtTheIdentityAndKeepThePivot) {
  for (MotionPreset p :
       {MotionPreset::Nod, MotionPreset::Shake, MotionPreset::Turn, MotionPreset::Walk}) {
    MotionPresetParams params = motion_preset_params(p);
    params.frames = 60;
    const PoseTrackData t = make_motion_track(params);
    ASSERT_EQ(t.frame_count(), 60u);
    EXPECT_EQ(t.frames_per_second, 30.0);
    EXPECT_EQ(t.rotations[0].coeffs(), Eigen::Quaternionf::Identity().coeffs());
    EXPECT_EQ(t.translations[0], Eigen::Vector3f::Zero());
    // Zero velocity at the start: the first step moves the pivot region far less than later ones.
    const Eigen::Vector3f probe = params.pivot + Eigen::Vector3f(0, 0.15f, 0.1f);
    const float first = (sample_pose(t, 1).apply(probe) - probe).norm();
    float largest = 0;
    for (std::size_t f = 1; f < 60; ++f)
      largest = std::max(
          largest, (sample_pose(t, f).apply(probe) - sample_pose(t, f - 1).apply(probe)).norm());
    EXPECT_LT(first, 0.2f * largest) << motion_preset_name(p);
    if (p != MotionPreset::Walk) {  // walk bobs the pivot itself
      for (std::size_t f = 0; f < 60; ++f)
        EXPECT_LT((sample_pose(t, f).apply(params.pivot) - params.pivot).norm(), 1e-6f);
    }
  }
}

TEST(MotionPresets, ReachTheirAmplitudes) {
  MotionPresetParams shake = motion_preset_params(MotionPreset::Shake);
  shake.frames = 300;
  shake.frames_per_second = 120;
  const PoseTrackData t = make_motion_track(shake);
  float yaw_max = 0;
  for (const auto& q : t.rotations) {
    const Eigen::Vector3f z = q * Eigen::Vector3f::UnitZ();
    EXPECT_NEAR(z.y(), 0.0f, 1e-6f);  // a pure yaw
    yaw_max = std::max(yaw_max, std::atan2(z.x(), z.z()));
  }
  EXPECT_NEAR(yaw_max, shake.amplitude, 0.01f);

  MotionPresetParams nod = motion_preset_params(MotionPreset::Nod);
  nod.frames = 120;
  const PoseTrackData n = make_motion_track(nod);
  float pitch_max = 0;
  for (const auto& q : n.rotations) pitch_max = std::max(pitch_max, Eigen::AngleAxisf(q).angle());
  EXPECT_NEAR(pitch_max, nod.amplitude, 0.01f);

  MotionPresetParams turn = motion_preset_params(MotionPreset::Turn);
  turn.frames = 61;  // one full turn-and-back at 0.5 Hz takes 2 s
  const PoseTrackData tt = make_motion_track(turn);
  EXPECT_NEAR(Eigen::AngleAxisf(tt.rotations[30]).angle(), turn.amplitude, 1e-5f);
  EXPECT_LT(Eigen::AngleAxisf(tt.rotations[60]).angle(), 1e-5f);

  MotionPresetParams walk = motion_preset_params(MotionPreset::Walk);
  walk.frames = 120;
  walk.ease_in = 0;
  const PoseTrackData w = make_motion_track(walk);
  float low = 0;
  for (std::size_t f = 0; f < w.frame_count(); ++f)
    low = std::min(low, sample_pose(w, f).apply(walk.pivot).y() - walk.pivot.y());
  EXPECT_NEAR(low, -walk.amplitude, 2e-3f);
}

TEST(MotionPresets, SamplingBetweenFramesAndBadParameters) {
  MotionPresetParams p = motion_preset_params(MotionPreset::Turn);
  p.frames = 10;
  const PoseTrackData t = make_motion_track(p);
  const RigidPose a = sample_pose(t, 3), b = sample_pose(t, 4), mid = sample_pose(t, 3.5);
  EXPECT_NEAR(rotation_angle_between(a, mid), rotation_angle_between(mid, b), 1e-6f);
  EXPECT_EQ(sample_pose(t, 100).rotation.coeffs(), t.rotations.back().coeffs());
  EXPECT_EQ(sample_pose(t, -5).rotation.coeffs(), t.rotations.front().coeffs());
  EXPECT_EQ(sample_pose(PoseTrackData{}, 2).translation, Eigen::Vector3f::Zero());
  const Eigen::Vector3f x(0.1f, 0.2f, 0.3f);
  EXPECT_LT((a.inverse().apply(a.apply(x)) - x).norm(), 1e-6f);

  for (auto bad : {+[](MotionPresetParams& q) { q.amplitude = -1; },
                   +[](MotionPresetParams& q) { q.frequency = std::nanf(""); },
                   +[](MotionPresetParams& q) { q.frames_per_second = 0; },
                   +[](MotionPresetParams& q) { q.frames = 0; },
                   +[](MotionPresetParams& q) { q.ease_in = -0.1f; },
                   +[](MotionPresetParams& q) { q.pivot.x() = INFINITY; }}) {
    MotionPresetParams q = motion_preset_params(MotionPreset::Nod);
    bad(q);
    EXPECT_THROW(make_motion_track(q), std::invalid_argument);
  }
}

}  // namespace
}  // namespace ss::anim
