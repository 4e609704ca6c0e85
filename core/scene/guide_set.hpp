#pragma once
// GuideSet payload: guide curves bound to a mesh node. Each guide's root sits on a face of the
// bound mesh, given by face index and barycentric coordinates.
#include "core/scene/strand_set.hpp"

#include <cstdint>
#include <vector>

namespace ss {

using NodeId = std::uint64_t;

struct GuideSetData {
  StrandSetData curves;                  // guide geometry, point 0 is the root
  NodeId mesh = 0;                       // node id of the mesh the roots are bound to, 0 = none
  std::vector<std::int32_t> root_faces;  // one per guide, -1 when unbound
  PointMatrix root_barycentric;          // guides x 3, weights of the face's three vertices
  PointMatrix guide_colors;              // empty, or guides x 3 display colour
};

}  // namespace ss
