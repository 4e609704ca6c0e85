#pragma once
// What a scene gives the animation: the hairstyle to animate (world coordinates, at the identity
// pose), the meshes that move with the head, the body it collides with, and the scene's pose
// track. Shared by the simulate command and the Animate workspace.
#include "core/dynamics/body_collider.hpp"
#include "core/scene/scene.hpp"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ss::dynamics {

struct AnimationSource {
  NodeId hair_node = 0;  // the strand set animated
  StrandSetData hair;    // its strands carried to world coordinates by the node's transform
  std::vector<NodeId> head_meshes;  // meshes that move rigidly with the head (every mesh)
  std::shared_ptr<const BodyCollider> collider;  // null when no mesh is closed
  std::string collider_note;                     // "mesh 'Head'", or why nothing collides
  NodeId collider_node = 0;
  std::optional<PoseTrackData> track;  // the first pose track of the scene, if any
  std::vector<std::string> notes;      // meshes that could not be colliders, and why
};

// The strand set to animate: `preferred` when it is a strand set with strands, else the visible
// strand set with the most strands, else any with strands; 0 when the scene has none.
NodeId pick_animated_strands(const Scene& scene, NodeId preferred = 0);

// The hairstyle of pick_animated_strands(scene, preferred) in world coordinates, with the
// collider built from the first closed mesh (meshes with a labelled scalp tried first) over the
// box the strands can reach. Throws std::runtime_error when the scene has no strands to animate.
AnimationSource animation_source(const Scene& scene, NodeId preferred = 0,
                                 const ColliderOptions& collider_options = {});

}  // namespace ss::dynamics
