#pragma once
// The scalp of a head mesh told by a capture: the head's vertices that the views which see them
// put inside the hair mask, cleaned into one smooth region. Metres, y up.
#include "core/fit/fit_problem.hpp"
#include "core/scene/mesh.hpp"

#include <vector>

namespace ss::fit {

struct ScalpLabelOptions {
  // Share of the vertex's prior label (Scalp = 1, Face = 0) in its scalp belief where enough
  // views see it; the rest is the share of those views that see hair there.
  float prior_weight = 0.4f;
  int min_views = 2;                    // views that must see a vertex for its vote to count
  int smoothing_iterations = 12;        // one-ring averages of the belief before the threshold
  float visibility_tolerance = 0.003f;  // metres: a vertex is seen when the first surface along
                                        // the camera ray lies no nearer than this before it
};

struct ScalpLabelStats {
  std::size_t head_vertices = 0;  // labelled Scalp or Face on entry
  std::size_t seen = 0;           // of those, seen by min_views views or more
  std::size_t scalp = 0;          // labelled Scalp on return
};

// Relabels the head part of `head` (its vertices labelled Scalp or Face; Body and the rest stay)
// as Scalp or Face from `views` (pinhole cameras and hair masks in the mesh's frame): a vertex's
// vote is the share of the views seeing it (in front, unoccluded by the mesh, facing the camera,
// inside the picture and the person) that put it in the hair mask. The belief mixes vote and
// prior, is smoothed over the mesh and thresholded at 1/2; the largest connected scalp region is
// kept and the non-scalp islands it encloses are filled. Throws std::invalid_argument for a mesh
// without labels, or without a head part, and for masks of the wrong size.
ScalpLabelStats label_scalp_from_views(MeshData& head, const std::vector<FitViewInput>& views,
                                       const ScalpLabelOptions& options = {});

}  // namespace ss::fit
