#pragma once
// Binding imported guide curves to a mesh: each root to the closest point of the mesh most roots
// lie on, as a face index and barycentric weights (GuideSetData). World coordinates, metres.
#include "core/geom/surface_query.hpp"
#include "core/scene/guide_set.hpp"

#include <vector>

namespace ss::groom {

struct GuideBinding {
  GuideSetData guides;      // curves as given; mesh = the chosen mesh's tag, 0 when none
  int mesh = -1;            // index into the candidates, -1 when no root was near any of them
  std::size_t unbound = 0;  // roots farther than the tolerance from the chosen mesh (face -1)
};

// Picks, among `meshes` (world transforms, tags are the node ids), the one with the most roots
// within `tolerance` metres, and binds every root within the tolerance of it to its closest
// point; the others stay unbound (root face -1, weights 0). Guides get the studio's guide
// colours. Throws std::invalid_argument for no candidate mesh or a negative tolerance.
GuideBinding bind_guides(const StrandSetData& curves, const std::vector<geom::SurfaceMesh>& meshes,
                         float tolerance);

}  // namespace ss::groom
