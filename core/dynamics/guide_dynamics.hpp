#pragma once
// Guide hair dynamics driven by the rigid motion of the head: dynamic follow-the-leader
// (Müller, Kim and Chentanez 2012) with shape constraints in the order TressFX uses them.
//
// The state lives in head coordinates (the frame of the rest groom, which the pose track moves:
// world = R head + t), so roots are pinned by copying their rest positions and collisions read
// the body's distance field without a transform. Inertia is exact nevertheless: every substep
// first re-expresses each point's world position and world velocity in the new head frame, so a
// head that turns or accelerates leaves the hair behind in the world. Per substep of length dt:
//   1. predict   p = x + dt e^(-damping dt) v + dt^2 g (all in the new head frame; g less the
//      gravity the groom already holds, see groom_holds_gravity), the step p - x clamped to
//      max_speed dt
//   2. global shape: p += k_g(t) (rest - p), pulling towards the rest groom
//   3. root to tip, one sweep: local shape, p_i += k_l(t) (p_{i-1} + l_i Q u_i - p_i), with Q the
//      smallest rotation taking the previous segment's rest direction to its current one (this
//      correction moves the point without giving it speed: as a velocity it would make each
//      segment a resonator driven by its parent and long strands would ring up); then
//      follow-the-leader p_i = p_{i-1} + l_i normalize(p_i - p_{i-1}), keeping the correction d_i
//   4. collisions: a point closer to the body than the margin is pushed out along the distance
//      field's gradient and its segment length restored (the second sweep)
//   5. velocity v_i = (p_i - x_i) / dt - s_damp d_{i+1} / dt, with friction on contact
//      (tangential speed scaled by 1 - friction, no speed into the body) and clamped to max_speed
// k = 1 - exp(-rate dt) turns the stiffness rates into per-substep fractions, so the motion does
// not depend much on the frame rate or the substep count; t is the arc parameter of the point
// (index / (points - 1)). Segments stay at their rest lengths to float precision.
//
// Guides are simulated in SIMD lanes (eight with AVX2, four with SSE2, chosen from the CPU) and
// in parallel over groups of lanes (TBB): every guide depends only on its own data, and no lane
// sees another, so the result is the same for any thread count and either instruction set.
#include "core/anim/rigid_pose.hpp"
#include "core/dynamics/body_collider.hpp"
#include "core/scene/strand_set.hpp"
#include "core/simd/simd_level.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ss::dynamics {

// A value along a strand: root + (tip - root) t^exponent for the arc parameter t in [0, 1].
// Infinity (a rate that pins to the rest shape) must be at both ends or at neither.
struct StiffnessCurve {
  float root = 0, tip = 0, exponent = 1;
  float at(float t) const {
    return root == tip ? root : root + (tip - root) * std::pow(t, exponent);
  }
};

struct DynamicsParams {
  int substeps = 2;                                         // per frame, 1..64
  Eigen::Vector3f gravity = Eigen::Vector3f(0, -9.81f, 0);  // world, m/s^2
  // The groom is the shape hair takes under gravity at the identity pose, so only the change of
  // gravity in the head's frame (R^T g - g) pulls on it; inertia acts in full. Off: all of g
  // acts and the groom sags until the shape stiffness holds it.
  bool groom_holds_gravity = true;
  float damping = 1.0f;  // 1/s: world velocity decays as exp(-damping t) (air drag)
  // s_damp of dynamic follow-the-leader, [0, 1]. Müller et al. use about 0.9; together with the
  // local shape constraint values above about 0.5 slowly ring up long strands at rest.
  float ftl_damping = 0.3f;
  StiffnessCurve global_shape{20.0f, 1.0f, 1.0f};   // rates, 1/s: pull towards the rest groom
  StiffnessCurve local_shape{200.0f, 20.0f, 1.0f};  // rates, 1/s: rest angle between segments
  float max_speed = 8.0f;  // m/s: clamp of the world speed of any point and of its step per substep
  float collision_margin = 0.001f;  // metres: points are kept this far outside the body
  float friction = 0.2f;            // [0, 1]: tangential speed lost on contact, per substep
  bool pin_root_segment = true;     // the first segment leaves the scalp at its rest angle
  float teleport_distance = 0.3f;   // metres: a frame whose roots jump farther teleports
  float teleport_angle = 1.2f;      // radians: so does a frame turning the head farther
  // Instruction set of the kernels (limited to what the CPU has): Avx2 and above run eight
  // lanes, Sse2 four. Either gives the same result.
  SimdLevel simd = SimdLevel::Best;
};

// Empty string when every field is in range; otherwise what is wrong.
std::string check_dynamics_params(const DynamicsParams& params);

// Wall-clock milliseconds spent per stage (summed over the frames they were added for).
struct StageTimes {
  double root_transform_ms = 0;  // head pose, moved roots and root frames
  double guide_sim_ms = 0;       // integration, shape constraints, inextensibility, velocities
  double collisions_ms = 0;      // distance-field projection and the length sweep after it
  double follow_ms = 0;          // guide rotations and the interpolation of every strand
  double total_ms() const { return root_transform_ms + guide_sim_ms + collisions_ms + follow_ms; }
  StageTimes& operator+=(const StageTimes& o);
};

// Indices of up to `count` strands with at least two points, chosen by farthest-point sampling of
// their roots starting from the highest root (lowest index on ties): well spread over the
// scalp. Deterministic. Throws std::invalid_argument for an invalid strand set.
std::vector<std::uint32_t> select_guides(const StrandSetData& strands, std::size_t count = 1000);

class GuideSimulator {
 public:
  // `rest` holds the guide curves at rest in head coordinates, root first. Strands of one point
  // are carried rigidly; zero-length segments stay zero-length (the point sits on its
  // predecessor; a warning counts them). The collider may be null (no collisions). Throws
  // std::invalid_argument for an invalid or empty set or bad parameters.
  GuideSimulator(const StrandSetData& rest, const DynamicsParams& params = {},
                 std::shared_ptr<const BodyCollider> collider = nullptr);
  ~GuideSimulator();
  GuideSimulator(GuideSimulator&&) noexcept;
  GuideSimulator& operator=(GuideSimulator&&) noexcept;

  std::size_t guide_count() const;
  const DynamicsParams& params() const;
  const StrandSetData& rest() const;
  const std::vector<std::string>& warnings() const;

  // The rest groom carried by `pose`, at rest (zero velocity); both stored frames are this one.
  void reset(const anim::RigidPose& pose = {});
  // Moves the hair rigidly with the head to `pose`: its shape and its motion relative to the head
  // are kept, no inertia is felt. Both stored frames become the current one.
  void teleport(const anim::RigidPose& pose);
  // Keeps the current shape and zeroes every velocity: the hair is still where it is (after a
  // settling run). Both stored frames become the current one.
  void freeze();
  // Advances one frame of `dt` seconds while the head moves from pose() to `pose` (slerped over
  // the substeps). A jump beyond teleport_distance or teleport_angle teleports instead; returns
  // true then. Adds the time taken to `times` when given (guide_sim_ms, collisions_ms). Throws
  // std::invalid_argument for a dt that is not finite and positive or a non-finite pose.
  bool step(const anim::RigidPose& pose, double dt, StageTimes* times = nullptr);

  // The head pose of the current frame and of the one before (the two states eq. 6 of HADES
  // conditions on).
  const anim::RigidPose& pose() const;
  const anim::RigidPose& previous_pose() const;
  // Guide points in head coordinates, rows in the layout of rest(): the current frame and the
  // one before.
  const PointMatrix& positions() const;
  const PointMatrix& previous_positions() const;
  // positions() carried to the world by pose().
  PointMatrix world_positions() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ss::dynamics
