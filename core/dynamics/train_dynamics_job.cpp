#include "core/dynamics/train_dynamics_job.hpp"

#include "core/dynamics/hair_animation.hpp"

#include <algorithm>

namespace ss::dynamics {

namespace {

// The training tracks and the options that hold the right ones out.
std::vector<PoseTrackData> training_tracks(const TrainDynamicsJobOptions& o,
                                           InertialTrainOptions& train) {
  if (!o.tracks.empty()) {
    train.held_out.clear();
    train.held_out_count = 1;
    return o.tracks;
  }
  const std::uint64_t seed = train.seed;
  train.held_out = make_training_tracks(1, o.frames, o.frames_per_second, seed + 1000003);
  return make_training_tracks(o.tracks_per_preset, o.frames, o.frames_per_second, seed);
}

// The guide curves at rest, as HairAnimation picks them (it also validates the hairstyle).
StrandSetData rest_guides(const AnimationSource& source, std::size_t guide_count) {
  HairAnimationOptions ho;
  ho.guide_count = guide_count;
  ho.settle_seconds = 0;
  const HairAnimation animation(source.hair, source.collider, ho);
  return animation.follower().guide_rest();
}

double job_fraction(const InertialTrainProgress& p) {
  static const char* stages[] = {"recording", "training", "evaluating"};
  int stage = 0;
  while (stage < 2 && p.stage != stages[stage]) ++stage;
  return (stage + p.fraction) / 3.0;
}

}  // namespace

TrainDynamicsJobResult run_train_dynamics_job(
    const AnimationSource& source, const TrainDynamicsJobOptions& options, JobProgress* progress,
    const std::function<void(const InertialTrainProgress&)>& on_progress) {
  InertialTrainOptions train = options.train;
  const std::vector<PoseTrackData> tracks = training_tracks(options, train);
  set_job_status(progress, "choosing the guides");
  const StrandSetData guides = rest_guides(source, options.guide_count);
  TrainDynamicsJobResult r;
  r.guides = guides.strand_count();
  r.training_tracks = tracks.size() - (options.tracks.empty() ? 0 : 1);
  r.training_guides = std::min(train.training_guides, guides.strand_count());
  r.trained = train_inertial_model(guides, source.collider, tracks, train,
                                   [&](const InertialTrainProgress& p) {
                                     set_job_status(progress, p.stage);
                                     set_job_fraction(progress, job_fraction(p));
                                     if (on_progress) on_progress(p);
                                     return !job_cancelled(progress);
                                   });
  if (r.trained.report.cancelled) throw JobCancelled();
  return r;
}

}  // namespace ss::dynamics
