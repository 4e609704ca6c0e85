#pragma once
// Fibre roots on the scalp: a labelled region of a mesh, sampled with uniform area density and
// blue-noise spacing. Metres.
#include "core/scene/mesh.hpp"
#include "core/scene/strand_set.hpp"

#include <cstdint>
#include <vector>

namespace ss::groom {

// Points on a mesh, each bound to a face by barycentric coordinates.
struct ScalpSamples {
  PointMatrix positions;            // K x 3
  PointMatrix normals;              // K x 3, unit: interpolated vertex normals (face normal
                                    // when the mesh has none)
  std::vector<std::int32_t> faces;  // K face indices of the mesh
  PointMatrix barycentric;          // K x 3 weights of the face's corners (fv_range order)
  std::size_t size() const { return faces.size(); }
};

struct ScalpSamplingOptions {
  RegionLabel label = RegionLabel::Scalp;  // faces whose three corners carry it are the scalp
  std::uint64_t seed = 1;
  float candidate_ratio = 5.0f;  // candidates drawn per kept root before elimination (>= 1)
};

// Total area (m^2) of the faces of `mesh` whose three corners carry `label`.
double labelled_area(const MeshData& mesh, RegionLabel label);

// `count` roots on the labelled faces by weighted sample elimination (Yuksel 2015): count *
// candidate_ratio candidates stratified over the cumulative face area (uniform density), then
// the candidate with the most crowded neighbourhood (weights (1 - d / 2 r_max)^8 within
// 2 r_max, with r_max = sqrt(A / (2 sqrt(3) count)) the densest-packing radius of `count` points
// on area A, and d clamped below at r_min = 0.65 r_max (1 - ratio^-1.5)) is removed until `count`
// remain. Time O(M log M) for M candidates. The result is in candidate order (which follows the
// faces), deterministic for (mesh, count, options) and independent of the thread count. Throws
// std::invalid_argument when count is 0 or above 4,000,000, candidate_ratio is below 1 or not
// finite, the mesh has no labels, or no face carries the label.
ScalpSamples sample_scalp(const MeshData& mesh, std::size_t count,
                          const ScalpSamplingOptions& options = {});

}  // namespace ss::groom
