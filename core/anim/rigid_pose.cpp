#include "core/anim/rigid_pose.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ss::anim {

Eigen::Vector3f RigidPose::apply(const Eigen::Vector3f& p) const {
  return transform_point(matrix(), translation, p);
}

RigidPose RigidPose::inverse() const {
  RigidPose r;
  r.rotation = rotation.conjugate();
  r.translation = -(r.rotation.toRotationMatrix() * translation);
  return r;
}

RigidPose sample_pose(const PoseTrackData& track, double frame) {
  RigidPose pose;
  const std::size_t n = std::min(track.rotations.size(), track.translations.size());
  if (n == 0) return pose;
  if (!(frame > 0)) frame = 0;  // also catches NaN
  const double last = static_cast<double>(n - 1);
  if (frame >= last) {
    pose.rotation = track.rotations[n - 1];
    pose.translation = track.translations[n - 1];
    return pose;
  }
  const std::size_t i = static_cast<std::size_t>(std::floor(frame));
  const float f = static_cast<float>(frame - static_cast<double>(i));
  if (f == 0.0f) {
    pose.rotation = track.rotations[i];
    pose.translation = track.translations[i];
    return pose;
  }
  pose.rotation = track.rotations[i].slerp(f, track.rotations[i + 1]).normalized();
  pose.translation = (1.0f - f) * track.translations[i] + f * track.translations[i + 1];
  return pose;
}

RigidPose sample_pose_at_time(const PoseTrackData& track, double seconds) {
  return sample_pose(track, seconds * track.frames_per_second);
}

float rotation_angle_between(const RigidPose& a, const RigidPose& b) {
  return a.rotation.angularDistance(b.rotation);
}

RigidPose checked_step_target(const RigidPose& target, double dt, const char* who) {
  if (!std::isfinite(dt) || dt <= 0)
    throw std::invalid_argument(std::string(who) + ": dt must be finite and positive");
  if (!target.rotation.coeffs().allFinite() || !target.translation.allFinite() ||
      !(target.rotation.norm() > 0))
    throw std::invalid_argument(std::string(who) + ": non-finite pose");
  RigidPose to = target;
  to.rotation.normalize();
  return to;
}

bool is_pose_jump(const RigidPose& from, const RigidPose& to, const Eigen::Vector3f& point,
                  float distance, float angle) {
  return (to.apply(point) - from.apply(point)).norm() > distance ||
         rotation_angle_between(from, to) > angle;
}

}  // namespace ss::anim
