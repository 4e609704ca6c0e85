#pragma once
// A coarse summary of one FitView's planes that lets the image terms skip most per-pixel reads.
// The image is cut into 8 x 8 pixel tiles (row-major, the last row and column partial); per tile
// a bit mask of the pixels whose orientation weight is positive, with their weight and the sine
// and cosine of their angle packed in tile order, and flags saying that the mask distance or the
// silhouette distance is zero over the tile grown by one pixel on every side, which is the
// footprint of a bilinear read at any point of the tile, and that the depth buffer has no
// surface behind the tile.
#include <cstddef>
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
  // Summed-area tables over the tiles, (tiles_x + 1) x (tiles_y + 1), row-major, entry (x, y)
  // counting the tiles left of x and above y: of tiles where a mask read may be non-zero (not
  // both kMaskZero and kSilhouetteZero), and of tiles with a weighted pixel. A strand whose
  // projection lies in tiles that count zero needs no per-point work for that term.
  std::vector<std::uint32_t> mask_open_sums, weighted_sums;
  // The same for tiles where the silhouette distance may be non-zero (not kSilhouetteZero).
  std::vector<std::uint32_t> silhouette_open_sums;
  // Per block of kDepthBlock x kDepthBlock pixels (row-major, blocks_x per row), the largest
  // FitView::depth_at over its pixels in the image (+inf where some has no surface): a strand
  // farther than that everywhere under it is hidden in the whole block.
  static constexpr int kDepthBlock = 16;
  int blocks_x = 0, blocks_y = 0;
  std::vector<float> block_max_depth;

  // The tiles [x0, x1] x [y0, y1] (inclusive) counted in `sums`.
  static std::uint32_t count(const std::uint32_t* sums, int tiles_x, int x0, int y0, int x1,
                             int y1) {
    const std::size_t w = static_cast<std::size_t>(tiles_x) + 1;
    return sums[(y1 + 1) * w + x1 + 1] - sums[y0 * w + x1 + 1] - sums[(y1 + 1) * w + x0] +
           sums[y0 * w + x0];
  }

  // True when built for a view of this size with planes of the matching sizes.
  bool matches(const FitView& view) const;
};

// Summarises `view` from its weight, angle, mask_distance, silhouette_distance and depth planes
// (a distance or depth plane of the wrong size counts as non-zero, or finite, everywhere).
// build_fit_problem stores it in FitView::index; a view whose planes change afterwards needs a
// new one. Throws std::invalid_argument for a weight or angle plane of the wrong size.
FitViewIndex index_fit_view(const FitView& view);

}  // namespace ss::fit
