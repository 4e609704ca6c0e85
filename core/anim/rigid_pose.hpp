#pragma once
// A rigid head pose (world from head: rotate, then translate) and the sampling of a pose track at
// fractional frames. Metres, right-handed, y up. Every point transform of the animation code goes
// through transform_point, so a root moved here and a root moved by the simulator agree to the
// last bit.
#include "core/scene/pose_track.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ss::anim {

struct RigidPose {
  Eigen::Quaternionf rotation = Eigen::Quaternionf::Identity();  // unit
  Eigen::Vector3f translation = Eigen::Vector3f::Zero();         // metres

  // Rotation matrix of `rotation` (assumed unit).
  Eigen::Matrix3f matrix() const { return rotation.toRotationMatrix(); }
  // R p + t with R = matrix().
  Eigen::Vector3f apply(const Eigen::Vector3f& p) const;
  // The pose that undoes this one: head from world.
  RigidPose inverse() const;
};

// R p + t, written out component by component so that every caller rounds identically.
inline Eigen::Vector3f transform_point(const Eigen::Matrix3f& R, const Eigen::Vector3f& t,
                                       const Eigen::Vector3f& p) {
  return Eigen::Vector3f(R(0, 0) * p.x() + R(0, 1) * p.y() + R(0, 2) * p.z() + t.x(),
                         R(1, 0) * p.x() + R(1, 1) * p.y() + R(1, 2) * p.z() + t.y(),
                         R(2, 0) * p.x() + R(2, 1) * p.y() + R(2, 2) * p.z() + t.z());
}

// Pose of frame `frame` of the track: frames are clamped to [0, frame_count - 1]; between two
// frames the rotation is slerped and the translation interpolated linearly. Identity for an empty
// track.
RigidPose sample_pose(const PoseTrackData& track, double frame);

// Pose at `seconds` (frame = seconds * frames_per_second).
RigidPose sample_pose_at_time(const PoseTrackData& track, double seconds);

// Angle of the rotation between two poses, radians in [0, pi].
float rotation_angle_between(const RigidPose& a, const RigidPose& b);

// The step target of a simulator `who` ("GuideSimulator::step"), checked and with its rotation
// normalised. Throws std::invalid_argument for dt not finite and positive or a non-finite or zero
// rotation, or non-finite translation.
RigidPose checked_step_target(const RigidPose& target, double dt, const char* who);

// True when going from `from` to `to` moves `point` (head coordinates) farther than `distance`
// (metres) or turns the head more than `angle` (radians): a jump to teleport through, not simulate.
bool is_pose_jump(const RigidPose& from, const RigidPose& to, const Eigen::Vector3f& point,
                  float distance, float angle);

}  // namespace ss::anim
