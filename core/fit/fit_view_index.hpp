#pragma once
// A coarse summary of one FitView's planes that lets the image terms skip most per-pixel reads.
// The image is cut into 8 x 8 pixel tiles (row-major, the last row and column partial); per tile
// a bit mask of the pixels whose orientation weight is positive, with their weight and the sine
// and cosine of their angle packed in tile order, and flags saying that the mask distance or the
// silhouette distance is zero over the tile grown by one pixel on every side, which is the
// footprint of a bilinear read at any point of the tile, and that the depth buffer has no
// surface behind the tile.
#include <cstdint>
#include <vector>

namespace ss::fit {

struct FitView;

struct FitViewTile {
  std::uint64_t weighted = 0;  // bit (y % 8) * 8 + x % 8 set where weight > 0
  std::uint32_t first = 0;     // index of the tile's first entry in FitViewIndex::samples
  std::uint32_t flags = 0;     // FitViewIndex::kMaskZero | kSilhouetteZero | kNoDepth
};

// One weighted pixel: its weight and the sine and cosine of its orientation angle.
struct OrientationSample {
  float weight = 0, sin_angle = 0, cos_angle = 1;
};

struct FitViewIndex {
  static constexpr int kTile = 8;  // pixels per tile side
  // kNoDepth: FitView::depth_at is +inf at every pixel of the tile.
  static constexpr std::uint32_t kMaskZero = 1, kSilhouetteZero = 2, kNoDepth = 4;
  int width = 0, height = 0;  // of the view it summarises; 0 when not built
  int tiles_x = 0, tiles_y = 0;
  std::vector<FitViewTile> tiles;          // tiles_x * tiles_y, row-major
  std::vector<OrientationSample> samples;  // the weighted pixels, tile after tile

  // True when built for a view of this size with planes of the matching sizes.
  bool matches(const FitView& view) const;
};

// Summarises `view` from its weight, angle, mask_distance, silhouette_distance and depth planes
// (a distance or depth plane of the wrong size counts as non-zero, or finite, everywhere).
// build_fit_problem stores it in FitView::index; a view whose planes change afterwards needs a
// new one. Throws std::invalid_argument for a weight or angle plane of the wrong size.
FitViewIndex index_fit_view(const FitView& view);

}  // namespace ss::fit
