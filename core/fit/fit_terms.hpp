#pragma once
// The loss terms of the strand fit, each a value and its analytic gradient. Point terms take the
// world positions (S * L x 3, strand after strand, root first) and add scale * dE/dp to
// *gradient (when not null); the prior terms work on the offsets of a StrandParam and add
// scale * dE/dd. Values are dimensionless: lengths are divided by `length_scale` (metres),
// angles are radians. Every term is a mean, so weights do not depend on the strand count.
// Evaluation is parallel over strands and deterministic (per-strand partial sums added in
// strand order).
#include "core/fit/fit_problem.hpp"
#include "core/fit/strand_param.hpp"
#include "core/simd/simd_level.hpp"

#include <atomic>
#include <span>
#include <vector>

namespace ss::fit {

struct VisibilityOptions {
  double tolerance = 0.015;  // a point is seen when at most this behind the depth buffer, metres
};

// The views an image term looks at: indices into problem.views, or empty for all of them. A
// subset's sum is scaled by (all views / subset size), so its expectation over random subsets is
// the full term.
using ViewSubset = std::span<const int>;

// Orientation (seed 000 eq. 7 applied to strands): for every segment and every view in which its
// midpoint projects inside the image, in front of the camera and visible, the π-periodic
// distance |Δ| between the projected segment's angle (orientation-map convention: direction
// (sin θ, cos θ), x right, y down) and the map's angle at that pixel, times the pixel's weight
// (hair mask x normalised 1/Var^2). Sum divided by the segment count S (L - 1).
// `cancel`, when given and set, is read before each view (of every block of strands): the views
// left are skipped and the value and gradient are partial (callers stopping on it discard
// them); the same for mask_term. Both are evaluated by image_terms.
double orientation_term(const FitProblem& problem, const Points& points, int L,
                        const VisibilityOptions& visibility, double scale, Points* gradient,
                        ViewSubset views = {}, const std::atomic<bool>* cancel = nullptr);

// Mask: for every point and view in which it projects inside the image, (D m / (f ℓ))^2 with D
// the bilinear distance (pixels) from the projection to the hair mask (for points the view
// sees) or to the person's silhouette (for points hidden behind the head or hair), m the view's
// mask_depth, f its focal length and ℓ = length_scale: points outside the hair are pulled in.
// Sum divided by S L V.
double mask_term(const FitProblem& problem, const Points& points, int L, double length_scale,
                 const VisibilityOptions& visibility, double scale, Points* gradient,
                 ViewSubset views = {}, const std::atomic<bool>* cancel = nullptr);

// Which image terms image_terms evaluates, and the factor of each one's gradient (the `scale`
// of orientation_term and mask_term).
struct ImageTermRequest {
  bool orientation = true, mask = true;
  double orientation_scale = 1, mask_scale = 1;
  // The vector instructions of the inner loops (limited to what the CPU has); every level gives
  // the same values up to rounding.
  SimdLevel simd = SimdLevel::Best;
};

// The values of the two image terms (0 for one not requested).
struct ImageTermValues {
  double orientation = 0, mask = 0;
};

// Orientation and mask in one pass, each as orientation_term and mask_term define it (the same
// values and gradients up to rounding): every point is projected once per view and the
// gradients of both are added to *gradient (when not null). `cancel` is read before each view
// of every block of strands; once set, the views left are skipped and the result is partial.
// Throws std::invalid_argument for a view index out of range, a view whose planes do not have
// its size, or (with the mask term) a view narrower or lower than 2 pixels.
ImageTermValues image_terms(const FitProblem& problem, const Points& points, int L,
                            double length_scale, const VisibilityOptions& visibility,
                            const ImageTermRequest& request, Points* gradient,
                            ViewSubset views = {}, const std::atomic<bool>* cancel = nullptr);

// Chamfer, one way: the mean over the surface samples of (distance to the nearest strand point /
// ℓ)^2. The nearest point is found on a uniform grid (exact; ties to the lower index) within
// `reach` metres; a sample with no strand point that near costs (reach / ℓ)^2 and pulls nothing
// (the mask and volume terms bring strands there), which bounds the search.
double chamfer_term(const FitProblem& problem, const Points& points, int L, double length_scale,
                    double scale, Points* gradient, double reach = 0.05);

// Volume: the mean over non-root points of (max(φ(p), 0) / ℓ)^2, φ the volume's signed distance
// (trilinear): points outside the hair volume, or inside the head, are pushed back.
double volume_term(const FitProblem& problem, const Points& points, int L, double length_scale,
                   double scale, Points* gradient);

// Segment length preservation: mean over segments of ((|d_j| - l_j) / l_j)^2, with l_j =
// rest_length[s] of the segment's strand.
double length_term(const StrandParam& param, const std::vector<double>& rest_length, double scale,
                   Points* offset_gradient);

// Curvature smoothness: mean over consecutive segment pairs of |d_{j+1} - d_j|^2 / l_s^2 (the
// squared second difference of the points, relative to the rest segment length).
double curvature_term(const StrandParam& param, const std::vector<double>& rest_length,
                      double scale, Points* offset_gradient);

}  // namespace ss::fit
