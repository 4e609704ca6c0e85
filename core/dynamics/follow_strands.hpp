#pragma once
// Follow strands: every strand of a hairstyle moves like its k = 4 nearest guides by root position
// (inverse squared distance weights, normalised, as in HADES), in root frames.
//
// Each guide segment's motion is a rotation: along the guide, a frame is carried from the root
// by the smallest rotation between consecutive segment directions, both at rest and now, and
// the segment's rotation is now-frame x rest-frame^-1, expressed in the guide's root frame
// (tangent, bitangent, scalp normal; core/groom's root frames). A strand blends the rotations of
// its guides at the same arc parameter (quaternions, signs aligned, normalised), applies them to
// its own rest segments in its own root frame and sums them from its root. So a strand keeps its
// own shape (curls included) and its segment lengths exactly, reproduces a guide it coincides
// with, and at rest reproduces itself. The root is the rest root moved rigidly by the pose,
// transform_point(R, t, root), bit for bit; guide strands are the simulated guides themselves.
#include "core/anim/rigid_pose.hpp"
#include "core/dynamics/body_collider.hpp"
#include "core/scene/strand_set.hpp"
#include "core/simd/simd_level.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ss::dynamics {

struct FollowOptions {
  int neighbours = 4;  // k nearest guides by root position, 1..4
  // Also keep strand points out of the body, in the same pass as the interpolation: a point
  // inside the margin is moved on its segment's sphere around the point before it onto the
  // margin's plane (exact segment lengths). Off here; SimulateJobOptions (the simulate command,
  // the Animate bake) turns it on, since followers only follow their guides and without it sink
  // centimetres into the head.
  bool collide = false;
  float collision_margin = 0.0005f;  // metres, when collide is set
  // Instruction set of the kernels (limited to what the CPU has): Avx2 and above run eight
  // lanes, Sse2 four. Guide rotations agree exactly; strand points within float rounding (the
  // sums along a strand are grouped by the lane count).
  SimdLevel simd = SimdLevel::Best;
};

class StrandFollower {
 public:
  // `rest`: every strand at rest, head coordinates, root first; `guides`: the indices of the
  // strands that are simulated guides (for example select_guides(rest)). Root normals come from
  // rest.root_normals, or else (with a warning) from the first segment's direction. The collider
  // is used only with options.collide. Throws std::invalid_argument for an invalid or empty set,
  // no guides, a guide index out of range or repeated, or neighbours outside [1, 4].
  StrandFollower(const StrandSetData& rest, const std::vector<std::uint32_t>& guides,
                 const FollowOptions& options = {},
                 std::shared_ptr<const BodyCollider> collider = nullptr);
  ~StrandFollower();
  StrandFollower(StrandFollower&&) noexcept;
  StrandFollower& operator=(StrandFollower&&) noexcept;

  std::size_t strand_count() const;
  std::size_t guide_count() const;
  const std::vector<std::uint32_t>& guides() const;
  // The guides' rest curves (strands `guides()` of rest, in that order), for the simulator.
  const StrandSetData& guide_rest() const;
  const std::vector<std::string>& warnings() const;
  // Guides of strand s and their weights (unused slots weigh 0).
  const std::array<std::uint32_t, 4>& strand_guides(std::size_t s) const;
  const std::array<float, 4>& strand_weights(std::size_t s) const;

  // Root transform stage: every root moved by the pose and every root frame rotated with it.
  void set_pose(const anim::RigidPose& pose);
  // The guides' current points in head coordinates, rows in the layout of guide_rest() (as
  // GuideSimulator::positions()); computes the segment rotations. Throws std::invalid_argument
  // for a matrix of another size.
  void update_guides(const PointMatrix& guide_positions);
  // Every strand in world coordinates for the pose of set_pose, in the layout of rest; root
  // normals are rotated with the head, colours and thickness copied from rest.
  void interpolate(StrandSetData& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ss::dynamics
