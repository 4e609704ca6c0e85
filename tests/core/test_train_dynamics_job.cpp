// The train-dynamics job as the train-dynamics command and the Animate workspace run it.
#include <gtest/gtest.h>

#include "core/dynamics/simulate_job.hpp"
#include "core/dynamics/train_dynamics_job.hpp"

namespace ss::dynamics {
namespace {

TrainDynamicsJobOptions tiny() {
  TrainDynamicsJobOptions o;
  o.guide_count = 12;
  o.tracks_per_preset = 1;
  o.frames = 6;
  o.train.training_guides = 4;
  o.train.hidden = {8};
  o.train.epochs = 2;
  o.train.batches_per_epoch = 3;
  o.train.batch_size = 16;
  o.train.timing_frames = 0;
  o.train.settle_seconds = 0;
  return o;
}

TEST(TrainDynamicsJob, TrainsOnPresetsAndHoldsOutAnotherDraw) {
  const AnimationSource source = demo_animation_source(synthetic::HairPreset::Straight);
  JobProgress progress;
  std::vector<std::string> stages;
  const TrainDynamicsJobResult r =
      run_train_dynamics_job(source, tiny(), &progress, [&](const InertialTrainProgress& p) {
        if (stages.empty() || stages.back() != p.stage) stages.push_back(p.stage);
      });
  EXPECT_EQ(r.guides, 12u);
  EXPECT_EQ(r.training_tracks, 4u);
  EXPECT_EQ(r.training_guides, 4u);
  EXPECT_GT(r.trained.model.parameter_count(), 0u);
  EXPECT_GT(r.trained.report.held_out.frames, 0u);
  EXPECT_FALSE(r.trained.report.cancelled);
  EXPECT_EQ(stages.front(), "recording");
  EXPECT_GT(progress.fraction(), 0.6);
}

TEST(TrainDynamicsJob, CancelThrows) {
  const AnimationSource source = demo_animation_source(synthetic::HairPreset::Straight);
  JobProgress progress;
  progress.request_cancel();
  EXPECT_THROW(run_train_dynamics_job(source, tiny(), &progress), JobCancelled);
}

}  // namespace
}  // namespace ss::dynamics
