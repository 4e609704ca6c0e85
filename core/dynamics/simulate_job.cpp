#include "core/dynamics/simulate_job.hpp"

#include "core/synthetic/demo_scene.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace ss::dynamics {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

StageTimes mean_of(const StageTimes& sum, double frames) {
  StageTimes m;
  m.root_transform_ms = sum.root_transform_ms / frames;
  m.guide_sim_ms = sum.guide_sim_ms / frames;
  m.collisions_ms = sum.collisions_ms / frames;
  m.follow_ms = sum.follow_ms / frames;
  return m;
}

std::vector<std::string> track_warnings(const PoseTrackData& track, std::size_t frames,
                                        const HairAnimationOptions& options) {
  std::vector<std::string> w;
  if (track.frame_count() < frames)
    w.push_back(std::to_string(track.frame_count()) + " frames for " + std::to_string(frames) +
                " asked; the last pose is held");
  if (options.model &&
      std::abs(options.model->frame_seconds * track.frames_per_second - 1.0) > 1e-3)
    w.push_back("the model was trained at " + std::to_string(1.0 / options.model->frame_seconds) +
                " fps, the track runs at " + std::to_string(track.frames_per_second) +
                " fps; the learned motion will be off");
  return w;
}

}  // namespace

AnimationSource demo_animation_source(synthetic::HairPreset preset, std::uint64_t seed,
                                      Scene* scene_out) {
  Scene local;
  Scene& scene = scene_out ? *scene_out : local;
  const synthetic::DemoNodes nodes = synthetic::build_demo_scene(scene, preset, seed);
  AnimationSource s;
  s.hair = *scene.find(nodes.hair)->as<StrandSetData>();
  if (scene_out) {
    s.hair_node = nodes.hair;
    s.head_meshes = {nodes.head};
  }
  synthetic::HeadParams head;
  head.seed = seed;
  Eigen::Vector3f lo, hi;
  strand_reach_box(s.hair, &lo, &hi);
  s.collider =
      std::make_shared<BodyCollider>(collider_from_shape(synthetic::HeadShape(head), lo, hi));
  s.collider_note = "the analytic demo bust";
  return s;
}

SimulateJobResult run_simulate_job(
    const AnimationSource& source, const PoseTrackData& track, const SimulateJobOptions& options,
    JobProgress* progress, const std::function<void(std::size_t, const HairAnimation&)>& on_frame) {
  if (track.frame_count() == 0) throw std::invalid_argument("simulate: the track is empty");
  if (!std::isfinite(track.frames_per_second) || track.frames_per_second <= 0)
    throw std::invalid_argument("simulate: the track's frame rate must be positive");
  SimulateJobResult r;
  r.frames = options.frames ? options.frames : track.frame_count();
  r.frames_per_second = track.frames_per_second;
  r.warnings = track_warnings(track, r.frames, options.animation);
  set_job_status(progress, "setting up the animation");
  const auto t0 = Clock::now();
  HairAnimation animation(source.hair, source.collider, options.animation);
  r.setup_ms = ms_since(t0);
  r.guides = animation.simulator().guide_count();
  for (const std::string& w : animation.warnings()) r.warnings.push_back(w);
  set_job_status(progress, "simulating");
  StageTimes sum;
  const double dt = 1.0 / track.frames_per_second;
  for (std::size_t f = 0; f < r.frames; ++f) {
    throw_if_cancelled(progress);
    const anim::RigidPose pose = anim::sample_pose(track, static_cast<double>(f));
    if (f == 0) {
      animation.reset(pose, dt);
    } else {
      r.teleported_frames += animation.step(pose, dt) ? 1 : 0;
      sum += animation.last_times();
    }
    r.measures.merge(animation.measure());
    if (on_frame) on_frame(f, animation);
    set_job_fraction(progress, static_cast<double>(f + 1) / static_cast<double>(r.frames));
  }
  r.mean_times = mean_of(sum, r.frames > 1 ? static_cast<double>(r.frames - 1) : 1.0);
  return r;
}

}  // namespace ss::dynamics
