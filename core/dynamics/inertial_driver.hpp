#pragma once
// Guides driven by the learned inertial model (inertial_model.hpp) instead of the simulator:
// per frame every free guide point is moved by the model's predicted offset change, the roots
// (and the pinned first segment) are put back on the scalp exactly, a follow-the-leader sweep
// from the root restores every segment to its rest length, and points inside the body are
// pushed out along its distance field (lengths restored again). Same coordinates and state as
// GuideSimulator: head coordinates, the current and the previous frame (positions and poses).
// Deterministic for any thread count (every point's prediction depends only on its own inputs).
#include "core/anim/rigid_pose.hpp"
#include "core/dynamics/body_collider.hpp"
#include "core/dynamics/guide_dynamics.hpp"
#include "core/dynamics/inertial_model.hpp"
#include "core/scene/strand_set.hpp"

#include <memory>
#include <vector>

namespace ss::dynamics {

class InertialDriver {
 public:
  // `rest`: the guide curves at rest in head coordinates, root first (as GuideSimulator). From
  // `params` it takes pin_root_segment, collision_margin and the teleport thresholds. The
  // collider may be null. Throws std::invalid_argument for an invalid or empty set, a null or
  // invalid model, or bad parameters.
  InertialDriver(const StrandSetData& rest, std::shared_ptr<const InertialModel> model,
                 const DynamicsParams& params = {},
                 std::shared_ptr<const BodyCollider> collider = nullptr);
  ~InertialDriver();
  InertialDriver(InertialDriver&&) noexcept;
  InertialDriver& operator=(InertialDriver&&) noexcept;

  std::size_t guide_count() const;
  const StrandSetData& rest() const;
  const InertialModel& model() const;

  // Starts still at `pose` from `start` (head coordinates in the layout of rest(), for example
  // a settled GuideSimulator's positions) or, when null, from the rest groom: both stored frames
  // are that state (HADES: body and hair are still at time 0). Throws std::invalid_argument for
  // a non-finite pose or a start of another size.
  void reset(const anim::RigidPose& pose, const PointMatrix* start = nullptr);
  // One frame of dt seconds towards `pose`. A jump beyond the teleport thresholds keeps the
  // shape relative to the head and forgets the motion; returns true then. Adds the time taken
  // to times->guide_sim_ms when given. Throws std::invalid_argument for a bad dt or pose.
  bool step(const anim::RigidPose& pose, double dt, StageTimes* times = nullptr);

  const anim::RigidPose& pose() const;
  const anim::RigidPose& previous_pose() const;
  const PointMatrix& positions() const;           // head coordinates, layout of rest()
  const PointMatrix& previous_positions() const;  // the frame before

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ss::dynamics
