#include "core/scene/node.hpp"

namespace ss {

namespace {
constexpr NodeKind kKinds[] = {NodeKind::Group,    NodeKind::Mesh,      NodeKind::StrandSet,
                               NodeKind::GuideSet, NodeKind::CameraRig, NodeKind::ImageLayer,
                               NodeKind::PoseTrack};
}

const char* node_kind_name(NodeKind kind) {
  switch (kind) {
    case NodeKind::Group:
      return "Group";
    case NodeKind::Mesh:
      return "Mesh";
    case NodeKind::StrandSet:
      return "StrandSet";
    case NodeKind::GuideSet:
      return "GuideSet";
    case NodeKind::CameraRig:
      return "CameraRig";
    case NodeKind::ImageLayer:
      return "ImageLayer";
    case NodeKind::PoseTrack:
      return "PoseTrack";
  }
  return "Group";
}

bool parse_node_kind(const std::string& name, NodeKind* kind) {
  for (NodeKind k : kKinds)
    if (name == node_kind_name(k)) {
      *kind = k;
      return true;
    }
  return false;
}

NodeKind payload_kind(const Payload& payload) {
  // The variant's alternatives are listed in NodeKind order.
  return kKinds[payload.index()];
}

}  // namespace ss
