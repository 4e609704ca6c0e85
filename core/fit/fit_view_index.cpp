#include "core/fit/fit_view_index.hpp"

#include "core/fit/fit_problem.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ss::fit {

bool FitViewIndex::matches(const FitView& view) const {
  const std::size_t n = static_cast<std::size_t>(view.width) * view.height;
  return width > 0 && width == view.width && height == view.height &&
         tiles.size() == static_cast<std::size_t>(tiles_x) * tiles_y &&
         tiles_x == (view.width + kTile - 1) / kTile &&
         tiles_y == (view.height + kTile - 1) / kTile &&
         mask_open_sums.size() == (tiles.size() + tiles_x + tiles_y + 1) &&
         weighted_sums.size() == mask_open_sums.size() &&
         silhouette_open_sums.size() == mask_open_sums.size() &&
         blocks_x == (view.width + kDepthBlock - 1) / kDepthBlock &&
         blocks_y == (view.height + kDepthBlock - 1) / kDepthBlock &&
         block_max_depth.size() == static_cast<std::size_t>(blocks_x) * blocks_y &&
         view.weight.size() == n && view.angle.size() == n && view.mask_distance.size() == n &&
         view.silhouette_distance.size() == n;
}

namespace {

// Which of the view's optional planes are present (matching its size).
struct ViewPlanes {
  bool mask = false, silhouette = false, depth = false;
};

// Checks the planes every view has and reports which optional ones it has.
ViewPlanes checked_planes(const FitView& view) {
  const int W = view.width, H = view.height;
  if (W <= 0 || H <= 0)
    throw std::invalid_argument("index_fit_view: view size " + std::to_string(W) + "x" +
                                std::to_string(H));
  const std::size_t n = static_cast<std::size_t>(W) * H;
  const auto check = [&](const char* what, std::size_t got) {
    if (got != n)
      throw std::invalid_argument("index_fit_view: " + std::string(what) + " has " +
                                  std::to_string(got) + " pixels, the view " + std::to_string(n));
  };
  check("weight", view.weight.size());
  check("angle", view.angle.size());
  ViewPlanes planes;
  planes.mask = view.mask_distance.size() == n;
  planes.silhouette = view.silhouette_distance.size() == n;
  planes.depth =
      view.depth_step >= 1 && view.depth_width >= 0 && view.depth_height >= 0 &&
      view.depth.size() == static_cast<std::size_t>(view.depth_width) * view.depth_height;
  return planes;
}

// The tiles' flags: zero mask or silhouette distance over the tile grown by a pixel (the
// bilinear footprint), and no depth anywhere in it. Per row of tiles, whether each pixel column
// has a non-zero distance in the rows the grown tiles cover; then the grown tile is zero when
// its columns are.
void flag_tiles(const FitView& view, const ViewPlanes& planes, FitViewIndex* index) {
  constexpr int T = FitViewIndex::kTile;
  const int W = view.width, H = view.height;
  std::vector<std::uint8_t> col_mask(static_cast<std::size_t>(W)), col_sil(col_mask.size());
  for (int ty = 0; ty < index->tiles_y; ++ty) {
    const int y_lo = std::max(0, ty * T - 1), y_hi = std::min(H - 1, ty * T + T);
    std::fill(col_mask.begin(), col_mask.end(), 0);
    std::fill(col_sil.begin(), col_sil.end(), 0);
    for (int y = y_lo; y <= y_hi; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) * W;
      for (int x = 0; x < W; ++x) {
        col_mask[x] |= !planes.mask || view.mask_distance[row + x] != 0;
        col_sil[x] |= !planes.silhouette || view.silhouette_distance[row + x] != 0;
      }
    }
    for (int tx = 0; tx < index->tiles_x; ++tx) {
      const int x_lo = std::max(0, tx * T - 1), x_hi = std::min(W - 1, tx * T + T);
      bool mask_zero = true, sil_zero = true;
      for (int x = x_lo; x <= x_hi; ++x) {
        mask_zero = mask_zero && !col_mask[x];
        sil_zero = sil_zero && !col_sil[x];
      }
      // depth_at at any point of pixel x reads column floor(x / step).
      bool no_depth = planes.depth;
      for (int y = ty * T; no_depth && y < std::min(H, ty * T + T); ++y)
        for (int x = tx * T; no_depth && x < std::min(W, tx * T + T); ++x)
          no_depth = std::isinf(view.depth_at(x, y)) && view.depth_at(x, y) > 0;
      FitViewTile& tile = index->tiles[static_cast<std::size_t>(ty) * index->tiles_x + tx];
      tile.flags = (mask_zero ? FitViewIndex::kMaskZero : 0u) |
                   (sil_zero ? FitViewIndex::kSilhouetteZero : 0u) |
                   (no_depth ? FitViewIndex::kNoDepth : 0u);
    }
  }
}

// Weighted pixels, tile after tile, in bit order within a tile: each tile's bit set and first
// sample, and the samples (weight, sin and cos of the angle).
void collect_samples(const FitView& view, FitViewIndex* index) {
  constexpr int T = FitViewIndex::kTile;
  const int W = view.width, H = view.height;
  for (int ty = 0; ty < index->tiles_y; ++ty)
    for (int tx = 0; tx < index->tiles_x; ++tx) {
      FitViewTile& tile = index->tiles[static_cast<std::size_t>(ty) * index->tiles_x + tx];
      tile.first = static_cast<std::uint32_t>(index->samples.size());
      for (int dy = 0; dy < T; ++dy) {
        const int y = ty * T + dy;
        if (y >= H) break;
        for (int dx = 0; dx < T; ++dx) {
          const int x = tx * T + dx;
          if (x >= W) break;
          const std::size_t p = static_cast<std::size_t>(y) * W + x;
          const float w = view.weight[p];
          if (!(w > 0)) continue;
          tile.weighted |= std::uint64_t(1) << (dy * T + dx);
          const double a = view.angle[p];
          index->samples.push_back(
              {w, static_cast<float>(std::sin(a)), static_cast<float>(std::cos(a))});
        }
      }
    }
}

// The summed-area tables over the tiles, so that a strand's box asks in four reads whether a
// term has anything to read under it.
void sum_open_tiles(FitViewIndex* index) {
  const std::size_t w = static_cast<std::size_t>(index->tiles_x) + 1;
  index->mask_open_sums.assign(w * (index->tiles_y + 1), 0);
  index->weighted_sums.assign(index->mask_open_sums.size(), 0);
  index->silhouette_open_sums.assign(index->mask_open_sums.size(), 0);
  constexpr std::uint32_t both = FitViewIndex::kMaskZero | FitViewIndex::kSilhouetteZero;
  for (int ty = 0; ty < index->tiles_y; ++ty)
    for (int tx = 0; tx < index->tiles_x; ++tx) {
      const FitViewTile& tile = index->tiles[static_cast<std::size_t>(ty) * index->tiles_x + tx];
      const std::size_t at = (ty + 1) * w + tx + 1, up = ty * w + tx + 1, left = at - 1;
      index->mask_open_sums[at] = index->mask_open_sums[up] + index->mask_open_sums[left] -
                                  index->mask_open_sums[up - 1] + ((tile.flags & both) != both);
      index->weighted_sums[at] = index->weighted_sums[up] + index->weighted_sums[left] -
                                 index->weighted_sums[up - 1] + (tile.weighted != 0);
      index->silhouette_open_sums[at] =
          index->silhouette_open_sums[up] + index->silhouette_open_sums[left] -
          index->silhouette_open_sums[up - 1] + ((tile.flags & FitViewIndex::kSilhouetteZero) == 0);
    }
}

// The largest depth under each block of kDepthBlock pixels (+inf without a depth buffer), so
// that a chunk of points behind all of it is known hidden without per-point tests.
void block_depth_maxima(const FitView& view, const ViewPlanes& planes, FitViewIndex* index) {
  constexpr int B = FitViewIndex::kDepthBlock;
  const int W = view.width, H = view.height;
  index->blocks_x = (W + B - 1) / B;
  index->blocks_y = (H + B - 1) / B;
  index->block_max_depth.assign(static_cast<std::size_t>(index->blocks_x) * index->blocks_y,
                                std::numeric_limits<float>::infinity());
  if (!(planes.depth && view.depth_width > 0 && view.depth_height > 0)) return;
  for (int by = 0; by < index->blocks_y; ++by)
    for (int bx = 0; bx < index->blocks_x; ++bx) {
      // The depth pixels under the block's image pixels: columns floor(x / step).
      const int i0 = bx * B / view.depth_step, i1 = (std::min(W, bx * B + B) - 1) / view.depth_step;
      const int j0 = by * B / view.depth_step, j1 = (std::min(H, by * B + B) - 1) / view.depth_step;
      float deepest = -std::numeric_limits<float>::infinity();
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i)
          deepest = i < view.depth_width && j < view.depth_height
                        ? std::max(deepest,
                                   view.depth[static_cast<std::size_t>(j) * view.depth_width + i])
                        : std::numeric_limits<float>::infinity();
      // A NaN depth is skipped: no point counts as seen in front of it either.
      index->block_max_depth[static_cast<std::size_t>(by) * index->blocks_x + bx] = deepest;
    }
}

}  // namespace

FitViewIndex index_fit_view(const FitView& view) {
  const ViewPlanes planes = checked_planes(view);
  constexpr int T = FitViewIndex::kTile;
  const int W = view.width, H = view.height;
  FitViewIndex index;
  index.width = W;
  index.height = H;
  index.tiles_x = (W + T - 1) / T;
  index.tiles_y = (H + T - 1) / T;
  index.tiles.resize(static_cast<std::size_t>(index.tiles_x) * index.tiles_y);
  flag_tiles(view, planes, &index);
  collect_samples(view, &index);
  sum_open_tiles(&index);
  block_depth_maxima(view, planes, &index);
  return index;
}

}  // namespace ss::fit
