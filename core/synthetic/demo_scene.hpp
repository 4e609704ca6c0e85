#pragma once
// The demo scene the studio opens on, and that tests and benchmarks use: a procedural head and
// bust, a synthetic hairstyle, guide curves picked from it and a ring of cameras.
#include "core/scene/guide_set.hpp"
#include "core/scene/mesh.hpp"
#include "core/scene/scene.hpp"
#include "core/scene/strand_set.hpp"
#include "core/synthetic/hairstyle.hpp"

#include <cstdint>

namespace ss::synthetic {

// `count` guides taken from `hair` by farthest-point sampling of the roots (starting at the
// highest root), bound to the mesh node `mesh_node`: each root's closest face of `head` and its
// barycentric coordinates there. Guide curves copy the strands (points, root normal, colours);
// guide_colors are distinct display hues. Fewer guides when hair has fewer strands. Throws
// std::invalid_argument for an empty or invalid strand set or an empty mesh.
GuideSetData pick_guides(const StrandSetData& hair, const MeshData& head, NodeId mesh_node,
                         std::size_t count = 48);

struct DemoNodes {
  NodeId head = 0, hair = 0, guides = 0, cameras = 0;
};

// Adds "Head" (Mesh), "Hair" (StrandSet), "Guides" (GuideSet; the Groom workspace draws them) and
// "Cameras" (CameraRig) to `scene` through its ordinary add() (the caller owns undo), built from
// the preset and seed: the head from HeadParams{seed}, the hair from hair_params(preset) with that
// seed, 48 guides and the default 16-camera ring. Deterministic for (preset, seed).
DemoNodes build_demo_scene(Scene& scene, HairPreset preset, std::uint64_t seed = 1);

}  // namespace ss::synthetic
