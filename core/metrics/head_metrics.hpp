#pragma once
// How close a found head is to a reference head: surface distance over the head (scalp and
// face) and the overlap of the two scalps. Metres.
#include "core/scene/mesh.hpp"

namespace ss {

struct HeadAgreement {
  double mean_distance = 0;  // metres, from the reference's scalp and face vertices to `found`
  double p95_distance = 0;   // metres, 95th percentile of the same distances
  double scalp_iou = 0;      // over the reference's vertices (see compare_heads)
};

// Compares `found` with `reference` (both labelled, same frame): distances from every scalp or
// face vertex of the reference to the closest point of found's surface, and the scalp IoU over
// the reference's vertices, each taking the label of the nearest vertex of `found`:
// |both scalp| / |either scalp|. Throws std::invalid_argument for meshes without faces or
// labels.
HeadAgreement compare_heads(const MeshData& reference, const MeshData& found);

}  // namespace ss
