#pragma once
// The hair volume of a hairstyle: the solid between the scalp and the outer surface of the hair,
// built from strand points on a voxel grid (dilated, morphologically closed against the head),
// and its closed outer surface (hair and head as one closed mesh). The surface is what a depth
// camera sees of a person with hair; the volume is where fibres of a groom may go. Metres.
#include "core/geom/scalar_grid.hpp"
#include "core/scene/mesh.hpp"
#include "core/scene/strand_set.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <vector>

namespace ss::geom {

struct HairVolumeOptions {
  float cell = 0.004f;                 // voxel size, metres
  float closing_radius = 0.012f;       // closing ball radius: gaps narrower than twice this between
                                       // strands, or between strands and the head, become solid
  float margin = 0.004f;               // the outer surface lies this far beyond the solid voxels
  std::size_t max_nodes = 48'000'000;  // refuse grids larger than this
};

struct HairVolume {
  // Closed, oriented, manifold outer surface of hair and head together. Vertex labels: Hair
  // where the hair volume forms the surface, the head's own label (or Unlabelled) where the
  // bare head does.
  std::shared_ptr<const MeshData> surface;
  // Negative inside the hair volume (outside the head and inside the outer surface), positive
  // elsewhere; near the boundary it is the distance to it in metres (to the head surface on the
  // head side, to the solid voxels' offset on the outer side), so its gradient points outwards.
  ScalarGrid field;
  // Per cell (indexed like its lowest node; the last node layers are unused), the largest of
  // the cell's eight corner values of `field`. Trilinear values lie between the corners, so a
  // point in a cell whose entry is below -m is inside by at least m without interpolating.
  std::vector<float> field_cell_max;
  // Signed distance to the head surface (negative inside), metres, on the same grid; exact
  // (closest-triangle) within two cells of the head, a voxel estimate farther out.
  ScalarGrid head_distance;
};

// Builds the hair volume of `strands` growing from `head` (a closed mesh; the hair should lie
// outside it). The solid is ((strand voxels ∪ head) closed by a ball of closing_radius) minus
// (the head closed by the same ball), plus the strand voxels, so that concavities of the bare
// face (eye sockets, under the chin) are not filled; it is grown by `margin` and united with the
// head, and the result is made one piece: inside islands apart from the largest part (stray
// strand tips) are dropped and enclosed pockets filled. The outer surface is its boundary,
// extracted by marching cubes: one closed sheet, possibly with handles (hair hanging clear of
// the neck). Every strand point outside the head and off a dropped island lies inside the
// volume by construction (its cell's corners are solid). Deterministic for any thread count.
// About 0.4 s of CPU time for the demo (10k x 100 strands, 4 mm cells). Throws
// std::invalid_argument for invalid or empty strands, an empty or open head mesh, bad options or
// a grid above max_nodes.
HairVolume build_hair_volume(const MeshData& head, const StrandSetData& strands,
                             const HairVolumeOptions& options = {});

// True when p lies in the hair volume: outside the head and inside the outer surface (the
// volume's field is negative there). Points outside the volume's grid are outside.
bool is_inside_hair_volume(const HairVolume& volume, const Eigen::Vector3f& p);

// Share of strand points inside the hair volume, leaving out each strand's root (which sits on
// the scalp, on the volume's boundary) when skip_roots is set. 1 for a set without such points.
double hair_volume_inside_fraction(const HairVolume& volume, const StrandSetData& strands,
                                   bool skip_roots = true);

}  // namespace ss::geom
