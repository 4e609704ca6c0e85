#pragma once
// How well strands match a capture: per view the orientation error image (the strands' projected
// direction against the view's orientation map) and its mean, and P/R/F against the capture's
// ground truth; for a fit in progress and for any other strand set (another tool's fit) alike.
#include "core/fit/fit_pipeline.hpp"
#include "core/io/png_image.hpp"
#include "core/metrics/strand_metrics.hpp"

#include <vector>

namespace ss::fit {

// Heat map of the pi-periodic angle between the strands' projected direction and the view's map,
// inside the weighted hair pixels (0 blue .. 90 degrees red); other hair pixels grey, the rest
// dark. `head` occludes strands behind it (may be null). mean_degrees receives the mean error
// over the coloured pixels (0 when there are none).
Image8 orientation_error_image(const FitView& view, const StrandSetData& strands,
                               const MeshData* head, double* mean_degrees);

struct StrandSetScore {
  std::vector<PrfScore> prf;      // at kDefaultMetricThresholds; empty without a ground truth
  double mean_error_degrees = 0;  // in view `view`
  Image8 error_image;             // of view `view`
  int view = 0;
};

// Scores `strands` (metres, y up) against the prepared fit's views and ground truth: P/R/F when
// setup.truth is set, and the error image of `view` (clamped to the views there are). Throws
// std::invalid_argument for a setup without views.
StrandSetScore score_strand_set(const FitSetup& setup, const StrandSetData& strands, int view);

}  // namespace ss::fit
