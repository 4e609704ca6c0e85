#pragma once
// A hairstyle animated by a head motion: guides chosen from it and simulated (GuideSimulator),
// every strand following its nearest guides (StrandFollower), frame by frame, with the time of
// each stage and checks of the result (segment lengths, roots, penetration of the body).
#include "core/anim/rigid_pose.hpp"
#include "core/dynamics/body_collider.hpp"
#include "core/dynamics/follow_strands.hpp"
#include "core/dynamics/guide_dynamics.hpp"
#include "core/dynamics/inertial_driver.hpp"
#include "core/dynamics/inertial_model.hpp"
#include "core/scene/pose_track.hpp"
#include "core/scene/strand_set.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ss::dynamics {

// What moves the guides: the simulator, the learned inertial model (InertialDriver), or nothing
// (rigid hair: the settled groom carried by the head, no dynamics).
enum class GuideDriver { Simulate, Learned, Rigid };
// "simulate", "learned", "rigid".
const char* guide_driver_name(GuideDriver driver);
// Parses a name of guide_driver_name; false (and *driver untouched) for unknown names.
bool parse_guide_driver(const std::string& name, GuideDriver* driver);

struct HairAnimationOptions {
  std::size_t guide_count = 1000;  // simulated strands, chosen by select_guides
  GuideDriver driver = GuideDriver::Simulate;
  std::shared_ptr<const InertialModel> model;  // required by GuideDriver::Learned
  DynamicsParams dynamics;
  FollowOptions follow;
  // Simulated at the first pose, before the first frame, so the hair starts at rest under
  // gravity (HADES: body and hair are still at time 0); 0 starts from the groom as it is.
  double settle_seconds = 0.5;
};

struct FrameMeasures {
  double max_segment_length_error = 0;  // max |length - rest| / rest over non-zero segments
  double max_root_error_m = 0;          // farthest root from its rest root moved by the pose
  double max_penetration_m = 0;         // deepest point (roots excluded) inside the body field
  std::size_t penetrating_points = 0;   // points (roots excluded) with a negative distance
  FrameMeasures& merge(const FrameMeasures& other);  // the worse of both, counts added
};

// Measures `world` (strands in the layout of `rest`, world coordinates) against the rest groom
// carried by `pose` and against the collider (may be null: no penetration measured).
FrameMeasures measure_frame(const StrandSetData& world, const StrandSetData& rest,
                            const anim::RigidPose& pose, const BodyCollider* collider);

class HairAnimation {
 public:
  // `rest`: the hairstyle at rest in head coordinates (the world at the identity pose). The
  // collider may be null. Throws std::invalid_argument for an invalid or empty set, a set
  // without a strand of two points, or bad options (the learned driver without a valid model).
  // Every driver starts from the simulator's settled groom.
  HairAnimation(const StrandSetData& rest, std::shared_ptr<const BodyCollider> collider,
                const HairAnimationOptions& options = {});

  // The groom at `pose`, settled for options.settle_seconds in frames of `frame_seconds`.
  void reset(const anim::RigidPose& pose, double frame_seconds = 1.0 / 30.0);
  // One frame of dt seconds towards `pose`; strands() is that frame. Returns true when the frame
  // teleported (the pose jumped).
  bool step(const anim::RigidPose& pose, double dt);

  const StrandSetData& strands() const { return frame_; }
  const anim::RigidPose& pose() const;
  GuideDriver driver() const { return options_.driver; }
  // Guide points in head coordinates (layout of follower().guide_rest()) of the driver in use.
  const PointMatrix& guide_positions() const;
  const StageTimes& last_times() const { return times_; }
  const GuideSimulator& simulator() const { return sim_; }
  const StrandFollower& follower() const { return follower_; }
  const StrandSetData& rest() const { return rest_; }
  const BodyCollider* collider() const { return collider_.get(); }
  // Repairs and stand-ins reported by the simulator and the follower.
  std::vector<std::string> warnings() const;
  FrameMeasures measure() const { return measure_frame(frame_, rest_, pose(), collider_.get()); }

 private:
  void follow(StageTimes& times);

  StrandSetData rest_;
  std::shared_ptr<const BodyCollider> collider_;
  HairAnimationOptions options_;
  StrandFollower follower_;
  GuideSimulator sim_;
  std::unique_ptr<InertialDriver> learned_;  // GuideDriver::Learned only
  StrandSetData frame_;
  StageTimes times_;
};

// Animates `rest` through frames 0..frames-1 of `track` (a shorter track holds its last pose):
// frame 0 is the settled groom at the first pose, every later frame one step of 1 / fps. Calls
// `sink(frame, animation)` after each frame; the sink may read strands(), measure() and
// last_times(). Throws std::invalid_argument for an empty track or 0 frames.
void animate_track(HairAnimation& animation, const PoseTrackData& track, std::size_t frames,
                   const std::function<void(std::size_t, const HairAnimation&)>& sink);

}  // namespace ss::dynamics
