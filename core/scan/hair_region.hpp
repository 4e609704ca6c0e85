#pragma once
// Which vertices of a temporal average mesh are hair (seed 002 §7: registration must use the
// surface except the hair area, whose noise level is far higher).
//
// Why these cues: a time-of-flight pixel on hair integrates returns from fibres at many depths
// inside the hair volume, and they move; the depth flickers from frame to frame by centimetres
// where skin and cloth flicker by millimetres, and the scattered return is weaker. So a vertex's
// score is
//     s = log(depth variance + variance_floor) - amplitude_weight * log(amplitude + 1e-3),
// high for hair. The threshold is found automatically by Otsu's method on the histogram of s over
// the mesh (the scores of a person with hair are bimodal). When the two classes Otsu finds are
// not clearly apart (their mean scores differ by less than min_class_separation, e.g. a view
// without visible hair, or nearly all hair) the split is not trusted and the documented fallback
// applies: hair where the depth standard deviation exceeds fallback_sigma, a fixed sensor-level
// threshold. The raw labels are then cleaned on the pixel grid: a morphological opening (erode
// then dilate, 8-neighbourhood, opening_radius steps) removes speckle on noisy body edges, hair
// components smaller than min_hair_pixels are dropped, and non-hair islands smaller than
// min_hole_pixels entirely surrounded by hair are filled.
#include "core/scan/view_mesh.hpp"

#include <cstdint>
#include <vector>

namespace ss::scan {

struct HairRegionOptions {
  float amplitude_weight = 0.5f;      // 0 uses the depth variance alone
  float variance_floor = 1e-7f;       // m^2, keeps log finite for perfectly stable pixels
  float min_class_separation = 1.5f;  // natural-log units between the Otsu class means
  float fallback_sigma = 0.008f;      // metres of temporal depth deviation
  int opening_radius = 1;             // grid steps; 0 disables the opening
  int min_hair_pixels = 30;
  int min_hole_pixels = 30;
};

struct HairRegion {
  std::vector<std::uint8_t> hair;  // per vertex, 1 for hair
  float score_threshold = 0;       // on the score s above; hair is s > threshold
  bool used_fallback = false;      // the Otsu split was not trusted
  int hair_vertices = 0;
};

// Labels the vertices of `mesh` (needs depth_variance, amplitude and pixel per vertex and the
// image size). Throws std::invalid_argument on arrays of the wrong size or pixels outside the
// image.
HairRegion detect_hair_region(const ViewMesh& mesh, const HairRegionOptions& options = {});

// Runs detect_hair_region and stores the labels in mesh.hair.
HairRegion label_hair_region(ViewMesh& mesh, const HairRegionOptions& options = {});

}  // namespace ss::scan
