// The simulate job as the simulate command and the Animate workspace's bake run it.
#include <gtest/gtest.h>

#include "core/anim/motion_presets.hpp"
#include "core/dynamics/simulate_job.hpp"

namespace ss::dynamics {
namespace {

PoseTrackData shake(std::size_t frames) {
  anim::MotionPresetParams p = anim::motion_preset_params(anim::MotionPreset::Shake);
  p.frames = frames;
  return anim::make_motion_track(p);
}

SimulateJobOptions few_guides() {
  SimulateJobOptions o;
  o.animation.guide_count = 40;
  o.animation.settle_seconds = 0;
  return o;
}

TEST(SimulateJob, StrandsCollideByDefault) {
  EXPECT_TRUE(SimulateJobOptions{}.animation.follow.collide);
}

// The configuration the simulate command runs by default (every option at its default: 1000
// guides, strands colliding) on a short shake of the curly demo, the style that sinks deepest:
// no point of any strand more than 1 mm inside the body. The same run with only the guides
// colliding shows the measure covers the followers: they sink centimetres deep.
TEST(SimulateJob, DefaultsKeepEveryStrandOutOfTheHeadOnAShortShake) {
  const AnimationSource source = demo_animation_source(synthetic::HairPreset::Curly);
  SimulateJobOptions o;
  o.frames = 12;
  const SimulateJobResult r = run_simulate_job(source, shake(12), o);
  EXPECT_LE(r.measures.max_penetration_m, 1e-3);
  EXPECT_LT(r.measures.max_segment_length_error, 1e-3);
  EXPECT_EQ(r.measures.max_root_error_m, 0.0);
  SimulateJobOptions guides_only = o;
  guides_only.animation.follow.collide = false;
  EXPECT_GT(run_simulate_job(source, shake(12), guides_only).measures.max_penetration_m, 0.01);
}

TEST(SimulateJob, BakesEveryFrameAndHoldsTheLastPoseOfAShortTrack) {
  const AnimationSource source = demo_animation_source(synthetic::HairPreset::Straight);
  EXPECT_EQ(source.collider_note, "the analytic demo bust");
  SimulateJobOptions o = few_guides();
  o.frames = 5;
  JobProgress progress;
  std::vector<std::size_t> seen;
  const SimulateJobResult r =
      run_simulate_job(source, shake(3), o, &progress, [&](std::size_t f, const HairAnimation& a) {
        seen.push_back(f);
        EXPECT_EQ(a.strands().strand_count(), source.hair.strand_count());
      });
  EXPECT_EQ(r.frames, 5u);
  EXPECT_EQ(seen, (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(r.guides, 40u);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("3 frames for 5 asked"), std::string::npos);
  EXPECT_DOUBLE_EQ(progress.fraction(), 1.0);
}

TEST(SimulateJob, ZeroFramesBakeTheTrackAndCancelStops) {
  const AnimationSource source = demo_animation_source(synthetic::HairPreset::Straight);
  EXPECT_EQ(run_simulate_job(source, shake(2), few_guides()).frames, 2u);
  JobProgress progress;
  progress.request_cancel();
  EXPECT_THROW(run_simulate_job(source, shake(2), few_guides(), &progress), JobCancelled);
  EXPECT_THROW(run_simulate_job(source, PoseTrackData{}, few_guides()), std::invalid_argument);
}

}  // namespace
}  // namespace ss::dynamics
