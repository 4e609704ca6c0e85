#pragma once
// The strand fit: Adam on the per-segment offsets (or PCA coefficients) of a StrandParam against
// the terms of fit_terms.hpp, with the learning-rate schedule of seed 000 §1.4 (MultiStep, γ =
// 0.5, milestones at 40 %, 60 % and 80 % of the iterations: the seed's 40k/60k/80k of 100k
// scaled to the iteration count). Parallel over strands, deterministic for any thread count.
#include "core/fit/fit_problem.hpp"
#include "core/fit/fit_terms.hpp"
#include "core/fit/strand_param.hpp"
#include "core/fit/strand_pca.hpp"
#include "core/scene/strand_set.hpp"

#include <atomic>
#include <functional>
#include <vector>

namespace ss::fit {

enum class FitParametrisation { Offsets, Pca };

struct FitOptions {
  int iterations = 1000;
  // Adam step, in units of the initial mean segment length (the parameters are offsets divided
  // by it), so a step moves every segment end by at most about lr segment lengths. The seed's
  // 1e-3 acts on network weights; on offsets 3e-2 is what fits the synthetic scenes in a few
  // hundred iterations (docs/fit.md).
  double learning_rate = 3e-2;
  std::vector<double> milestones = {0.4, 0.6, 0.8};   // fractions of `iterations`
  double gamma = 0.5;                                 // learning-rate factor at each milestone
  double beta1 = 0.9, beta2 = 0.999, epsilon = 1e-8;  // Adam
  // Term weights. Chamfer 1 and PCA prior 1e-3 are seed 000 §1.4's (λ_chm, λ_prior). The
  // seed's orientation 0.01 and mask 0.01 weigh losses of a soft rasteriser normalised per
  // pixel; with these terms, normalised per segment and per point, the values below (measured
  // on the synthetic scenes, docs/fit.md) play the same roles. Volume has no published weight.
  double w_orientation = 5.0;
  double w_mask = 0.1;
  double w_chamfer = 1.0;
  double w_volume = 1.0;
  double w_length = 1e-2;
  double w_curvature = 1e-2;
  double w_pca = 1e-3;         // only with a prior
  double length_scale = 0.01;  // metres: the ℓ dividing distances in the terms
  VisibilityOptions visibility;
  double chamfer_reach = 0.05;  // metres, see chamfer_term
  // Views the image terms look at per iteration: 0 = all; else a batch of this many, cycling
  // through every view in a fixed interleaved order (stochastic batches as the seed trains with,
  // deterministic here).
  int views_per_iteration = 0;
  FitParametrisation parametrisation = FitParametrisation::Offsets;
  const StrandPca* prior = nullptr;  // regulariser (w_pca) and, with Pca, the parametrisation
  int snapshot_every = 10;           // strands in the progress every this many iterations
  // When given and set, the fit stops within one view's work of an image term: the iteration
  // under way is dropped (its step is not taken) and run_fit returns as cancelled.
  const std::atomic<bool>* cancel = nullptr;
};

// Values of the terms (unweighted) and the weighted total.
struct FitTerms {
  double orientation = 0, mask = 0, chamfer = 0, volume = 0, length = 0, curvature = 0, pca = 0;
  double total = 0;
};

struct FitProgress {
  int iteration = 0;  // 1-based: iterations done
  int iterations = 0;
  FitTerms terms;                          // at the start of this iteration (before its step)
  double seconds = 0;                      // wall time of this iteration
  double learning_rate = 0;                // used by this iteration's step
  const StrandSetData* strands = nullptr;  // after the step, every snapshot_every iterations
};

// Returns false to cancel; called once per iteration from the calling thread.
using FitCallback = std::function<bool(const FitProgress&)>;

struct FitResult {
  StrandParam param;              // after the last completed iteration
  std::vector<FitTerms> history;  // one per completed iteration
  std::vector<double> seconds;    // wall time per iteration
  FitTerms final_terms;           // evaluated at `param`; when cancelled, the last history entry
  bool cancelled = false;
};

// Evaluates every term at `param` (weights and options as in `options`); with a gradient
// pointer, fills the gradient of the weighted total wrt the offsets (S (L - 1) x 3).
FitTerms evaluate_fit(const FitProblem& problem, const StrandParam& param,
                      const std::vector<double>& rest_length, const FitOptions& options,
                      Points* offset_gradient, ViewSubset views = {});

// The views of iteration `iteration` (0-based) for options.views_per_iteration (empty = all).
std::vector<int> iteration_views(std::size_t view_count, int views_per_iteration, int iteration);

// Runs the fit from `initial`. Rest lengths of the prior are the initial strands' mean segment
// lengths. Throws std::invalid_argument for bad options (iterations < 0, non-positive learning
// rate or length scale, negative weights, Pca without a prior or with one of another L) or an
// initial parametrisation without strands.
FitResult run_fit(const FitProblem& problem, const StrandParam& initial, const FitOptions& options,
                  const FitCallback& callback = {});

}  // namespace ss::fit
