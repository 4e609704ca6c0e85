#pragma once
// The train-dynamics job: the learned inertial model (inertial_training.hpp) trained on the
// guides of a hairstyle, with the simulator's motion under head-motion presets (or given tracks)
// as training data, and its held-out error. The train-dynamics command and the Animate
// workspace both run it.
#include "core/dynamics/animation_source.hpp"
#include "core/dynamics/inertial_training.hpp"
#include "core/jobs/job_progress.hpp"

#include <cstdint>
#include <functional>
#include <vector>

namespace ss::dynamics {

struct TrainDynamicsJobOptions {
  // The guides of the hairstyle the model drives, chosen as simulate chooses them.
  std::size_t guide_count = 1000;
  // Training motion when `tracks` is empty: tracks_per_preset motions of each preset (nod,
  // shake, turn, walk) of `frames` frames at frames_per_second, amplitude and frequency drawn
  // around the defaults from train.seed; the held-out motion is one more round of another draw.
  std::size_t tracks_per_preset = 3;
  std::size_t frames = 90;
  double frames_per_second = 30;
  // Given tracks instead (two or more): the last one is held out.
  std::vector<PoseTrackData> tracks;
  // Network and training as InertialTrainOptions documents them (hidden 64,64; 40 epochs of 200
  // batches of 256; Adam 0.003; 128 guides simulated; seed 1). Its dynamics and settle_seconds
  // must match the animation the model will drive; held_out and held_out_count are set here.
  InertialTrainOptions train;
};

struct TrainDynamicsJobResult {
  InertialTrainResult trained;
  std::size_t guides = 0;           // guides of the hairstyle (the model's rest curves)
  std::size_t training_tracks = 0;  // motions trained on
  std::size_t training_guides = 0;  // guides simulated for the data
};

// Trains on `source.hair` (at rest in head coordinates) colliding with source.collider.
// `progress` (may be null) gets the stage as status ("recording", "training", "evaluating") and
// the fraction of the whole job; cancelling throws JobCancelled. `on_progress` (may be empty)
// sees every report of train_inertial_model, the loss per epoch among them. Throws
// std::invalid_argument for bad options or what the simulator refuses.
TrainDynamicsJobResult run_train_dynamics_job(
    const AnimationSource& source, const TrainDynamicsJobOptions& options,
    JobProgress* progress = nullptr,
    const std::function<void(const InertialTrainProgress&)>& on_progress = {});

}  // namespace ss::dynamics
