#pragma once
// A baked head-driven animation, as the exporters write it: a rigid pose per frame for the nodes
// that move with the head, and the strand points of every frame in world coordinates.
#include "core/scene/node.hpp"

#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <vector>

namespace ss {

// The rigid nodes (the head and bust) keep their rest placement and move by the pose
// (world' = pose * world). The strands replace one scene node (`replaces`) and are given whole
// per frame, all frames with the offsets of the first.
struct BakedAnimation {
  double frames_per_second = 30.0;
  std::vector<NodeId> rigid_nodes;            // scene nodes moved by the pose
  std::vector<Eigen::Quaternionf> rotations;  // per frame, world from head
  std::vector<Eigen::Vector3f> translations;  // per frame, metres
  std::string strands_name = "Hair";
  // Per frame, world coordinates, all with the offsets of the first; may be empty.
  std::vector<std::shared_ptr<const StrandSetData>> strand_frames;
  NodeId replaces = 0;  // scene node the strand frames stand for (not written at rest)
};

}  // namespace ss
