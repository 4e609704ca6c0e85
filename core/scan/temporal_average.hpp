#pragma once
// The temporal average mesh of a view (seed 002 §4): s_i = (1/t) sum_j m_i^j over its frames.
#include "core/scan/depth_mesh.hpp"
#include "core/scan/tof_capture.hpp"
#include "core/scan/view_mesh.hpp"

namespace ss::scan {

struct TemporalAverageOptions {
  DepthMeshOptions mesh;        // foreground thresholds (per frame) and sliver tests
  float outlier_sigmas = 3.0f;  // samples farther than this many sigma from the median are dropped
  // Floor on the robust sigma, metres: a pixel that barely moves would otherwise reject its
  // ordinary quantisation steps as outliers.
  float min_sigma = 0.001f;
  float min_share = 0.5f;  // a pixel needs this share of the frames as inlier foreground
  // Pixels whose inlier depth spread (standard deviation, metres) exceeds this are dropped: mixed
  // pixels flicker between surfaces by decimetres, hair by centimetres.
  float max_sigma = 0.08f;
};

// Per-pixel robust temporal statistics of a view: for each pixel its foreground samples (per
// frame thresholds), the median and a robust sigma (1.4826 x median absolute deviation, at least
// min_sigma); samples within outlier_sigmas of the median are the inliers; a pixel with fewer
// inliers than min_share of the frames or spread above max_sigma is dropped. Depth is the inlier
// mean, depth_variance the inlier variance (m^2), amplitude the inlier mean amplitude. The seed
// averages the frame meshes; each frame mesh is the depth image on the same pixel grid, so
// averaging corresponding vertices along their pixel rays is averaging depth per pixel, done here
// before triangulating once (robust to pixels that are valid in only some frames). Throws
// std::invalid_argument naming the view for no frames, frames of inconsistent size, bad
// intrinsics or no foreground left.
ViewMesh average_view_mesh(const TofView& view, const TemporalAverageOptions& options = {});

// The per-pixel images average_view_mesh triangulates: depth (0 = dropped), variance, amplitude.
struct AverageImages {
  std::vector<float> depth, variance, amplitude;
};
AverageImages average_view_images(const TofView& view, const TemporalAverageOptions& options = {});

}  // namespace ss::scan
