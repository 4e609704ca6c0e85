#include "core/fit/fit_solver.hpp"

#include "core/fit/adam.hpp"

#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace ss::fit {

namespace {

std::vector<double> rest_lengths(const StrandParam& param) {
  const std::size_t S = param.strand_count();
  const int G = param.segments();
  std::vector<double> rest(S);
  for (std::size_t s = 0; s < S; ++s) {
    double sum = 0;
    for (int j = 0; j < G; ++j)
      sum += param.offsets.row(static_cast<Eigen::Index>(s) * G + j).norm();
    rest[s] = std::max(sum / G, 1e-6);
  }
  return rest;
}

void check_options(const FitOptions& o, const StrandParam& param) {
  const auto bad = [](const std::string& what) {
    return std::invalid_argument("run_fit: " + what);
  };
  if (o.iterations < 0) throw bad("negative iteration count");
  if (!(o.learning_rate > 0) || !std::isfinite(o.learning_rate))
    throw bad("learning rate must be positive");
  if (!(o.length_scale > 0)) throw bad("length scale must be positive");
  if (!(o.chamfer_reach > 0)) throw bad("chamfer reach must be positive");
  if (!(o.gamma > 0) || !(o.beta1 >= 0 && o.beta1 < 1) || !(o.beta2 >= 0 && o.beta2 < 1) ||
      !(o.epsilon > 0))
    throw bad("bad Adam or schedule constants");
  for (double w :
       {o.w_orientation, o.w_mask, o.w_chamfer, o.w_volume, o.w_length, o.w_curvature, o.w_pca})
    if (!(w >= 0) || !std::isfinite(w)) throw bad("term weights must be finite and >= 0");
  if (o.parametrisation == FitParametrisation::Pca && !o.prior)
    throw bad("the PCA parametrisation needs a prior");
  if (o.prior && (o.prior->points != param.points))
    throw bad("the prior was fitted for another number of points per strand");
  if (param.strand_count() == 0) throw bad("no strands to fit");
}

}  // namespace

std::vector<int> iteration_views(std::size_t view_count, int views_per_iteration, int iteration) {
  std::vector<int> views;
  const int V = static_cast<int>(view_count);
  if (views_per_iteration <= 0 || views_per_iteration >= V) return views;
  // A stride near V / golden ratio, coprime with V, so consecutive batches spread over the rig.
  int stride = std::max(1, static_cast<int>(std::lround(V * 0.6180339887)));
  while (std::gcd(stride, V) != 1) ++stride;
  for (int k = 0; k < views_per_iteration; ++k) {
    const long long slot = static_cast<long long>(iteration) * views_per_iteration + k;
    views.push_back(static_cast<int>((slot % V) * stride % V));
  }
  return views;
}

FitTerms evaluate_fit(const FitProblem& problem, const StrandParam& param,
                      const std::vector<double>& rest_length, const FitOptions& options,
                      Points* offset_gradient, ViewSubset views) {
  // Kept between calls (per calling thread): a fit evaluates every iteration, and fresh
  // buffers of this size cost a page fault per 4 KiB page each time.
  thread_local Points points, point_grad;
  param_points(param, &points);
  Points* pg = nullptr;
  if (offset_gradient) {
    point_grad.setZero(points.rows(), 3);
    pg = &point_grad;
  }
  const int L = param.points;
  FitTerms t;
  // Once cancelled, the terms left are skipped: the caller drops this evaluation.
  const auto go = [&] {
    return !options.cancel || !options.cancel->load(std::memory_order_relaxed);
  };
  if (options.w_orientation > 0 || options.w_mask > 0) {
    // Both image terms in one pass over the views.
    ImageTermRequest request;
    request.orientation = options.w_orientation > 0;
    request.mask = options.w_mask > 0;
    request.orientation_scale = options.w_orientation;
    request.mask_scale = options.w_mask;
    const ImageTermValues image =
        image_terms(problem, points, L, options.length_scale, options.visibility, request, pg,
                    views, options.cancel);
    t.orientation = image.orientation;
    t.mask = image.mask;
  }
  if (options.w_chamfer > 0 && go())
    t.chamfer = chamfer_term(problem, points, L, options.length_scale, options.w_chamfer, pg,
                             options.chamfer_reach);
  if (options.w_volume > 0 && go())
    t.volume = volume_term(problem, points, L, options.length_scale, options.w_volume, pg);
  if (!go()) return t;
  if (offset_gradient) param_offset_gradient(param, point_grad, offset_gradient);
  if (options.w_length > 0)
    t.length = length_term(param, rest_length, options.w_length, offset_gradient);
  if (options.w_curvature > 0)
    t.curvature = curvature_term(param, rest_length, options.w_curvature, offset_gradient);
  if (options.prior && options.w_pca > 0)
    t.pca = strand_pca_prior(*options.prior, param, options.w_pca, offset_gradient);
  t.total = options.w_orientation * t.orientation + options.w_mask * t.mask +
            options.w_chamfer * t.chamfer + options.w_volume * t.volume +
            options.w_length * t.length + options.w_curvature * t.curvature + options.w_pca * t.pca;
  return t;
}

FitResult run_fit(const FitProblem& problem, const StrandParam& initial, const FitOptions& options,
                  const FitCallback& callback) {
  check_options(options, initial);
  FitResult result;
  result.param = initial;
  StrandParam& param = result.param;
  const std::vector<double> rest = rest_lengths(initial);
  const double unit = std::max(mean_segment_length(initial), 1e-6);
  const bool pca = options.parametrisation == FitParametrisation::Pca;
  const Eigen::Index S = static_cast<Eigen::Index>(param.strand_count());
  const Eigen::Index D = 3 * param.segments();

  // The optimised vector: offsets or coefficients, divided by the unit length.
  Eigen::MatrixXd coeff;
  if (pca) {
    coeff = pca_encode(*options.prior, param);
    pca_decode(*options.prior, coeff, &param);
  }
  const Eigen::Index K = pca ? options.prior->rank() : 0;
  const Eigen::Index n = pca ? S * K : S * D;
  Eigen::VectorXd m = Eigen::VectorXd::Zero(n), v = Eigen::VectorXd::Zero(n);
  Points grad(param.offsets.rows(), 3);
  Eigen::VectorXd gtheta(pca ? n : 0);
  StrandSetData snapshot;
  const auto cancel_requested = [&] {
    return options.cancel && options.cancel->load(std::memory_order_relaxed);
  };

  for (int it = 0; it < options.iterations; ++it) {
    const auto t0 = std::chrono::steady_clock::now();
    double lr = options.learning_rate;
    for (double f : options.milestones)
      if (it >= static_cast<int>(std::lround(f * options.iterations))) lr *= options.gamma;
    // evaluate_fit writes every entry of grad.
    const std::vector<int> views =
        iteration_views(problem.views.size(), options.views_per_iteration, it);
    const FitTerms terms = evaluate_fit(problem, param, rest, options, &grad, views);
    if (cancel_requested()) {
      result.cancelled = true;
      break;
    }
    // Gradient wrt the scaled parameters θ = x / unit: dE/dθ = unit dE/dx. With the subspace,
    // gtheta is laid out as coeff (column-major S x K); without it, the offsets' gradient is
    // read in place.
    if (pca) {
      const Eigen::MatrixXd& B = options.prior->basis;
      tbb::parallel_for(Eigen::Index(0), S, [&](Eigen::Index s) {
        const Eigen::VectorXd r =
            unit * (B.transpose() * Eigen::Map<const Eigen::VectorXd>(grad.data() + s * D, D));
        for (Eigen::Index k = 0; k < K; ++k) gtheta[s + k * S] = r[k];
      });
    }
    AdamStep adam;
    adam.beta1 = options.beta1;
    adam.beta2 = options.beta2;
    adam.epsilon = options.epsilon;
    adam.step = lr * unit;
    adam.bias1 = 1 - std::pow(options.beta1, it + 1);
    adam.bias2 = 1 - std::pow(options.beta2, it + 1);
    adam.gradient_scale = pca ? 1.0 : unit;
    const double* g_in = pca ? gtheta.data() : grad.data();
    double* x = pca ? coeff.data() : param.offsets.data();
    adam_update(adam, g_in, m.data(), v.data(), x, static_cast<std::size_t>(n));
    if (pca) pca_decode(*options.prior, coeff, &param);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    result.history.push_back(terms);
    result.seconds.push_back(seconds);
    if (callback) {
      FitProgress p;
      p.iteration = it + 1;
      p.iterations = options.iterations;
      p.terms = terms;
      p.seconds = seconds;
      p.learning_rate = lr;
      if (options.snapshot_every > 0 &&
          ((it + 1) % options.snapshot_every == 0 || it + 1 == options.iterations)) {
        snapshot = param_to_strands(param);
        p.strands = &snapshot;
      }
      if (!callback(p)) {
        result.cancelled = true;
        break;
      }
    }
  }
  if (result.cancelled)
    result.final_terms = result.history.empty() ? FitTerms{} : result.history.back();
  else
    result.final_terms = evaluate_fit(problem, param, rest, options, nullptr);
  return result;
}

}  // namespace ss::fit
