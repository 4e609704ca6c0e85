#pragma once
// Exact Euclidean distance transforms on regular grids (Felzenszwalb and Huttenlocher's lower
// envelope of parabolas, one axis at a time), for morphology and distance fields on voxels.
#include <cstdint>
#include <vector>

namespace ss::geom {

// Squared Euclidean distance, in cell units squared, from every node of an nx x ny x nz grid
// (x fastest) to the nearest node whose `feature` entry is non-zero; +infinity everywhere when
// no node is a feature. Deterministic for any thread count. Throws std::invalid_argument when
// feature.size() != nx * ny * nz or a size is not positive.
std::vector<float> squared_distance_transform(const std::vector<std::uint8_t>& feature, int nx,
                                              int ny, int nz);

}  // namespace ss::geom
