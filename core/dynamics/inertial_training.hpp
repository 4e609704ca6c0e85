#pragma once
// Training the learned inertial model (inertial_model.hpp) on sequences recorded from the guide
// simulator, and its error on held-out motion against the simulator and against rigid hair (the
// settled groom carried by the head, no dynamics).
#include "core/anim/rigid_pose.hpp"
#include "core/dynamics/body_collider.hpp"
#include "core/dynamics/guide_dynamics.hpp"
#include "core/dynamics/inertial_model.hpp"
#include "core/scene/pose_track.hpp"
#include "core/scene/strand_set.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ss::dynamics {

// Guide positions (head coordinates, layout of the rest curves) and head poses, frame by frame.
struct GuideSequence {
  double frame_seconds = 1.0 / 30.0;
  std::vector<anim::RigidPose> poses;
  std::vector<PointMatrix> positions;
  std::size_t frame_count() const { return poses.size(); }
};

// Simulates `rest` (guide curves at rest, head coordinates) through the frames of `track` the
// way HairAnimation does: settled for settle_seconds at the first pose, frozen (frame 0), then
// one step per frame. Throws std::invalid_argument for an empty track, a bad frame rate, or what
// GuideSimulator refuses.
GuideSequence record_guide_sequence(const StrandSetData& rest, const DynamicsParams& params,
                                    std::shared_ptr<const BodyCollider> collider,
                                    const PoseTrackData& track, double settle_seconds = 0.5);

// `per_preset` tracks of each motion preset (nod, shake, turn, walk, in that order for each
// round), amplitude and frequency drawn uniformly in [0.6, 1.4] times the preset's defaults,
// `frames` frames at `fps`. Deterministic for the seed; different seeds give different motions
// (held-out motion). Throws std::invalid_argument for 0 frames or a bad fps.
std::vector<PoseTrackData> make_training_tracks(std::size_t per_preset, std::size_t frames,
                                                double fps, std::uint64_t seed);

struct InertialTrainOptions {
  std::vector<int> hidden = {64, 64};  // hidden layer widths
  DynamicsParams dynamics;             // the simulator the model learns (and its pinning)
  double settle_seconds = 0.5;
  // Guides simulated for the training and held-out data: this many of the rest curves, chosen
  // by select_guides (guides are independent, so a subset moves as it would among all).
  std::size_t training_guides = 128;
  // Tracks used to measure the held-out error. Empty: the last held_out_count tracks of the
  // training list are held out instead (at least one track must remain for training).
  std::vector<PoseTrackData> held_out;
  std::size_t held_out_count = 1;
  int epochs = 40;
  std::size_t batches_per_epoch = 200;
  std::size_t batch_size = 256;
  float learning_rate = 3e-3f;  // Adam, cosine decay to 5 % over the run
  // Gaussian noise (metres) added to the previous offsets of every training sample, the target
  // still the simulator's: the model learns to correct its own drift in a rollout.
  float input_noise_m = 1e-3f;
  std::uint64_t seed = 1;
  // Frames of the first held-out track over which the speed of the learned driver and of the
  // simulator is measured on all of `rest` (0: not measured).
  std::size_t timing_frames = 30;
};

struct InertialErrors {
  std::size_t frames = 0;     // held-out frames compared (all tracks, frame 0 excluded)
  std::size_t points = 0;     // free guide points per frame
  double learned_mean_m = 0;  // mean distance of a point to the simulator's
  double learned_rms_m = 0;
  double learned_max_m = 0;
  double rigid_mean_m = 0;  // the same for rigid hair
  double rigid_rms_m = 0;
  double rigid_max_m = 0;
};

struct InertialReport {
  InertialErrors held_out;
  double final_loss = 0;              // mean training loss of the last epoch (normalised units)
  std::size_t steps = 0;              // Adam steps taken
  std::size_t training_samples = 0;   // point-frames available for training
  double learned_ms_per_frame = 0;    // learned driver on all of `rest`
  double simulator_ms_per_frame = 0;  // guide simulator on all of `rest`
  double training_seconds = 0;
  bool cancelled = false;
};

struct InertialTrainProgress {
  std::string stage;    // "recording", "training", "evaluating"
  double fraction = 0;  // of the stage, [0, 1]
  double loss = 0;      // latest epoch's mean loss while training
};

struct InertialTrainResult {
  InertialModel model;
  InertialReport report;
};

// Errors of the model's rollout (an InertialDriver started from frame 0 of each sequence) and
// of rigid hair (frame 0 carried by the head) against the sequences, over the free points
// (roots and the pinned segment excluded). `rest` is the guide set the sequences were
// recorded on. Throws std::invalid_argument for sequences of another layout.
InertialErrors evaluate_inertial_model(const std::shared_ptr<const InertialModel>& model,
                                       const StrandSetData& rest, const DynamicsParams& params,
                                       std::shared_ptr<const BodyCollider> collider,
                                       const std::vector<GuideSequence>& sequences);

// Records the tracks with the simulator, trains the model (Adam on mini-batches of random
// point-frames, single-threaded: the same seed gives the same model) and reports its held-out
// error and speed. `rest`: the guide curves at rest in head coordinates (for example
// HairAnimation::follower().guide_rest()). `progress` (may be empty) is called during each
// stage; returning false cancels: the model trained so far is returned with report.cancelled.
// Throws std::invalid_argument for bad options, fewer than two tracks without held-out ones, or
// what the simulator refuses.
InertialTrainResult train_inertial_model(
    const StrandSetData& rest, std::shared_ptr<const BodyCollider> collider,
    const std::vector<PoseTrackData>& tracks, const InertialTrainOptions& options = {},
    const std::function<bool(const InertialTrainProgress&)>& progress = {});

}  // namespace ss::dynamics
