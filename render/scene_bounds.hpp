#pragma once
// World-space bounding boxes of scene nodes (for framing the view and placing the grid).
#include "core/scene/scene.hpp"
#include "render/view_camera.hpp"

namespace ss {

// Bounds of one node's payload in world space (cameras count by their centres). Empty when the
// node has no geometry.
Bounds node_bounds(const Scene& scene, NodeId id);
// Union over nodes; `visible_only` skips hidden nodes and camera rigs (cameras sit far out and
// would shrink the subject in the view).
Bounds scene_bounds(const Scene& scene, bool visible_only);

}  // namespace ss
