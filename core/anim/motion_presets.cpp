#include "core/anim/motion_presets.hpp"

#include <cmath>
#include <stdexcept>

namespace ss::anim {

namespace {

constexpr double kPi = 3.14159265358979323846;

void check(const MotionPresetParams& p) {
  const auto bad = [](const char* what) {
    throw std::invalid_argument(std::string("motion preset: ") + what);
  };
  if (!std::isfinite(p.amplitude) || p.amplitude < 0) bad("amplitude must be finite and >= 0");
  if (!std::isfinite(p.frequency) || p.frequency < 0) bad("frequency must be finite and >= 0");
  if (!std::isfinite(p.ease_in) || p.ease_in < 0) bad("ease_in must be finite and >= 0");
  if (!std::isfinite(p.frames_per_second) || p.frames_per_second <= 0)
    bad("frames_per_second must be finite and positive");
  if (!p.pivot.allFinite()) bad("pivot must be finite");
}

double envelope(double t, double ease) {
  if (ease <= 0 || t >= ease) return 1.0;
  if (t <= 0) return 0.0;
  const double x = t / ease;
  return x * x * (3.0 - 2.0 * x);
}

}  // namespace

const char* motion_preset_name(MotionPreset preset) {
  switch (preset) {
    case MotionPreset::Nod:
      return "nod";
    case MotionPreset::Shake:
      return "shake";
    case MotionPreset::Turn:
      return "turn";
    case MotionPreset::Walk:
      return "walk";
  }
  return "shake";
}

bool parse_motion_preset(const std::string& name, MotionPreset* preset) {
  for (MotionPreset p :
       {MotionPreset::Nod, MotionPreset::Shake, MotionPreset::Turn, MotionPreset::Walk})
    if (name == motion_preset_name(p)) {
      *preset = p;
      return true;
    }
  return false;
}

MotionPresetParams motion_preset_params(MotionPreset preset) {
  MotionPresetParams p;
  p.preset = preset;
  switch (preset) {
    case MotionPreset::Nod:
      p.amplitude = 0.3f;
      p.frequency = 1.0f;
      break;
    case MotionPreset::Shake:
      p.amplitude = 0.5f;
      p.frequency = 1.5f;
      break;
    case MotionPreset::Turn:
      p.amplitude = 1.0f;
      p.frequency = 0.5f;
      break;
    case MotionPreset::Walk:
      p.amplitude = 0.03f;
      p.frequency = 2.0f;
      break;
  }
  return p;
}

void motion_pose(const MotionPresetParams& p, double seconds, Eigen::Quaternionf* rotation,
                 Eigen::Vector3f* translation) {
  check(p);
  const double e = envelope(seconds, p.ease_in);
  const double phase = 2.0 * kPi * p.frequency * seconds;
  const double A = p.amplitude;
  double pitch = 0, yaw = 0, roll = 0, bob = 0;
  switch (p.preset) {
    case MotionPreset::Nod:
      pitch = A * e * std::sin(phase);
      break;
    case MotionPreset::Shake:
      yaw = A * e * std::sin(phase);
      break;
    case MotionPreset::Turn:
      yaw = A * 0.5 * (1.0 - std::cos(phase));
      break;
    case MotionPreset::Walk: {
      const double s = A / 0.03;
      bob = -A * e * 0.5 * (1.0 - std::cos(phase));
      pitch = s * 0.04 * e * std::sin(phase);
      roll = s * 0.03 * e * std::sin(0.5 * phase);
      break;
    }
  }
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d pivot = p.pivot.cast<double>();
  const Eigen::Vector3d t = pivot - q.toRotationMatrix() * pivot + Eigen::Vector3d(0, bob, 0);
  *rotation = q.normalized().cast<float>();
  *translation = t.cast<float>();
}

PoseTrackData make_motion_track(const MotionPresetParams& params) {
  check(params);
  if (params.frames == 0 || params.frames > 10'000'000)
    throw std::invalid_argument("motion preset: frames must be in [1, 10000000]");
  PoseTrackData track;
  track.frames_per_second = params.frames_per_second;
  track.rotations.resize(params.frames);
  track.translations.resize(params.frames);
  for (std::size_t f = 0; f < params.frames; ++f)
    motion_pose(params, static_cast<double>(f) / params.frames_per_second, &track.rotations[f],
                &track.translations[f]);
  return track;
}

}  // namespace ss::anim
