#pragma once
// PoseTrack payload: per-frame rigid transforms (world from head), sampled at a fixed rate.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace ss {

struct PoseTrackData {
  double frames_per_second = 30.0;
  std::vector<Eigen::Quaternionf> rotations;
  std::vector<Eigen::Vector3f> translations;  // metres

  std::size_t frame_count() const { return rotations.size(); }
};

}  // namespace ss
