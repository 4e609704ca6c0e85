#pragma once
// A scene node: stable id, kind, name, parent, local transform, flags and an immutable payload.
// Payloads are shared snapshots: an edit installs a new payload and bumps the revision, so undo
// keeps old payloads cheaply and other threads can keep reading the snapshot they hold.
#include "core/scene/camera_rig.hpp"
#include "core/scene/guide_set.hpp"
#include "core/scene/image_layer.hpp"
#include "core/scene/mesh.hpp"
#include "core/scene/pose_track.hpp"
#include "core/scene/strand_set.hpp"
#include "core/scene/transform.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <variant>

namespace ss {

enum class NodeKind : std::uint8_t {
  Group,
  Mesh,
  StrandSet,
  GuideSet,
  CameraRig,
  ImageLayer,
  PoseTrack
};
const char* node_kind_name(NodeKind kind);
// Parses a kind name as written by node_kind_name; returns false for unknown names.
bool parse_node_kind(const std::string& name, NodeKind* kind);

using Payload =
    std::variant<std::monostate, std::shared_ptr<const MeshData>,
                 std::shared_ptr<const StrandSetData>, std::shared_ptr<const GuideSetData>,
                 std::shared_ptr<const CameraRigData>, std::shared_ptr<const ImageLayerData>,
                 std::shared_ptr<const PoseTrackData>>;

// The node kind a payload alternative belongs to (Group for monostate).
NodeKind payload_kind(const Payload& payload);

struct Node {
  NodeId id = 0;
  NodeKind kind = NodeKind::Group;
  std::string name;
  NodeId parent = 0;  // 0 = child of the root
  Transform local;
  bool visible = true;
  bool selected = false;
  std::uint64_t revision = 0;  // bumped (scene-wide monotonic) on every change of this node
  Payload payload;

  template <class T>
  std::shared_ptr<const T> as() const {
    const auto* p = std::get_if<std::shared_ptr<const T>>(&payload);
    return p ? *p : nullptr;
  }
};

}  // namespace ss
