#pragma once
// The simulate job: a hairstyle baked under a head-pose track, frame by frame (HairAnimation:
// guides simulated, driven by the learned model or carried rigidly; every strand following its
// nearest guides). The simulate command and the Animate workspace's bake both run it.
#include "core/dynamics/animation_source.hpp"
#include "core/dynamics/hair_animation.hpp"
#include "core/jobs/job_progress.hpp"
#include "core/scene/pose_track.hpp"
#include "core/synthetic/hairstyle.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace ss::dynamics {

// The demo hairstyle of `preset` and `seed` (10,000 strands, metres, y up, head at the origin)
// with the analytic demo bust as collider over the box the strands can reach. With `scene`, the
// demo scene (synthetic::build_demo_scene) is built into it, for writers that need the head mesh
// too, and the source names its nodes: hair_node the hair, head_meshes the head.
AnimationSource demo_animation_source(synthetic::HairPreset preset, std::uint64_t seed = 1,
                                      Scene* scene = nullptr);

struct SimulateJobOptions {
  // As HairAnimationOptions documents them (1,000 simulated guides, the simulator as driver,
  // 0.5 s settling at the first pose), except that every strand collides with the body, not
  // only the guides: hair should not pass through the head whatever follows the guides.
  HairAnimationOptions animation = [] {
    HairAnimationOptions o;
    o.follow.collide = true;
    return o;
  }();
  // Frames to bake; 0 bakes the track's frames. A shorter track holds its last pose.
  std::size_t frames = 0;
};

struct SimulateJobResult {
  std::size_t frames = 0;
  double frames_per_second = 30;  // the track's
  std::size_t guides = 0;         // guides driven
  StageTimes mean_times;          // per frame, the settled frame 0 excluded (milliseconds)
  FrameMeasures measures;         // the worst over all frames
  std::size_t teleported_frames = 0;
  double setup_ms = 0;  // building the animation (guide choice, binding, settling excluded)
  // A track shorter than the frames asked, a model trained at another frame rate, and what
  // HairAnimation noted.
  std::vector<std::string> warnings;
};

// Bakes `source.hair` (at rest in head coordinates) under `track` (at least one frame, positive
// frame rate). Frame 0 is the settled groom at the first pose, every later frame one step of
// 1 / fps. Calls `on_frame(frame, animation)` after each frame; it may read strands(), pose(),
// guide_positions(), measure() and last_times(). `progress` (may be null) gets the fraction of
// frames done; cancelling throws JobCancelled between frames. Throws std::invalid_argument for an
// empty track, a bad frame rate or what HairAnimation refuses.
SimulateJobResult run_simulate_job(
    const AnimationSource& source, const PoseTrackData& track, const SimulateJobOptions& options,
    JobProgress* progress = nullptr,
    const std::function<void(std::size_t frame, const HairAnimation& animation)>& on_frame = {});

}  // namespace ss::dynamics
