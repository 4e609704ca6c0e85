#pragma once
// Procedural head motions: nod (pitch about x), shake (yaw about y), turn (a yaw to one side and
// back) and walk (a vertical bob with a little pitch and roll), rotating about a pivot (the neck).
// Metres, radians, y up, the face looks towards +z.
#include "core/scene/pose_track.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <string>

namespace ss::anim {

enum class MotionPreset { Nod, Shake, Turn, Walk };
// "nod", "shake", "turn", "walk".
const char* motion_preset_name(MotionPreset preset);
// Parses a name of motion_preset_name; false (and *preset untouched) for unknown names.
bool parse_motion_preset(const std::string& name, MotionPreset* preset);

// Top of the demo bust's neck (core/synthetic/head_mesh), where its head turns.
inline Eigen::Vector3f demo_neck_pivot() {
  return Eigen::Vector3f(0.0f, -0.06f, -0.02f);
}

struct MotionPresetParams {
  MotionPreset preset = MotionPreset::Shake;
  float amplitude = 0.5f;  // radians (nod, shake: peak angle; turn: the angle turned to); metres
                           // for walk (peak-to-peak vertical bob)
  float frequency = 1.5f;  // Hz: swings (nod, shake), steps (walk), turn-and-back cycles (turn)
  double frames_per_second = 30.0;
  std::size_t frames = 90;
  float ease_in = 0.25f;  // seconds over which nod, shake and walk grow from rest (smoothstep), so
                          // the motion starts with zero velocity; 0 starts at full amplitude
  Eigen::Vector3f pivot = demo_neck_pivot();  // rotations keep this point fixed (head coordinates)
};

// Defaults per preset: nod 0.3 rad at 1 Hz, shake 0.5 rad at 1.5 Hz, turn 1.0 rad at 0.5 Hz,
// walk 0.03 m at 2 steps per second; 90 frames at 30 fps.
MotionPresetParams motion_preset_params(MotionPreset preset);

// The head pose at `seconds` from the start (world from head): rotation R about the pivot and
// translation pivot - R pivot (+ the bob for walk). Frame 0 is the identity.
//   nod:   pitch(t) = A e(t) sin(2 pi f t)
//   shake: yaw(t)   = A e(t) sin(2 pi f t)
//   turn:  yaw(t)   = A (1 - cos(2 pi f t)) / 2
//   walk:  y(t) = -A e(t) (1 - cos(2 pi f t)) / 2, pitch = (A / 0.03) 0.04 e(t) sin(2 pi f t),
//          roll = (A / 0.03) 0.03 e(t) sin(pi f t)
// with e(t) the ease-in envelope. Throws std::invalid_argument for non-finite or negative
// amplitude, frequency or ease_in, a non-positive or non-finite frame rate, or a non-finite pivot.
void motion_pose(const MotionPresetParams& params, double seconds, Eigen::Quaternionf* rotation,
                 Eigen::Vector3f* translation);

// params.frames poses sampled at params.frames_per_second. Throws std::invalid_argument as
// motion_pose, and for 0 frames or more than 10 million.
PoseTrackData make_motion_track(const MotionPresetParams& params);

}  // namespace ss::anim
