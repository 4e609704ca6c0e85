#include "app/cli/fit_command.hpp"

#include "core/fit/fit_pipeline.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/strand_file.hpp"
#include "core/metrics/strand_metrics.hpp"

#include <nlohmann/json.hpp>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

namespace ss::cli {

namespace {

namespace fs = std::filesystem;

nlohmann::json terms_json(const fit::FitTerms& t) {
  return {{"orientation", t.orientation},
          {"mask", t.mask},
          {"chamfer", t.chamfer},
          {"volume", t.volume},
          {"length", t.length},
          {"curvature", t.curvature},
          {"pca", t.pca},
          {"total", t.total}};
}

std::string prf_line(const std::vector<PrfScore>& scores) {
  std::string s;
  char buf[96];
  for (std::size_t i = 0; i < scores.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%g mm/%g°: P %.1f R %.1f F %.1f", i ? "; " : "",
                  1000 * kDefaultMetricThresholds[i].radius_m,
                  kDefaultMetricThresholds[i].angle_deg, 100 * scores[i].precision,
                  100 * scores[i].recall, 100 * scores[i].f);
    s += buf;
  }
  return s;
}

}  // namespace

namespace {

// The command's words as the fit pipeline's options. Throws UsageError.
struct FitCommand {
  fit::FitJobOptions job;
  fs::path out;
  std::optional<fs::path> report;
};

FitCommand parse_fit_command(const Args& args) {
  FitCommand c;
  const auto capture = args.get("capture");
  if (!capture) throw UsageError("--capture DIR is required");
  c.job.capture = *capture;
  const auto out = args.get("out");
  if (!out) throw UsageError("--out FILE is required");
  c.out = *out;
  if (!is_strand_write_file(c.out))
    throw UsageError(c.out.string() +
                     ": unknown strand file extension (.hair, .data, .bin, .ply, .obj)");
  if (auto n = args.get("iterations"))
    c.job.solver.iterations = static_cast<int>(parse_count_in(*n, "iterations", 0, 10'000'000));
  if (auto i = args.get("init"); i && !fit::parse_init_method(*i, &c.job.init))
    throw UsageError("--init: unknown initialisation '" + *i + "' (groom, grow)");
  if (auto m = args.get("mesh")) c.job.hair_mesh = *m;
  if (auto h = args.get("head")) c.job.head_mesh = *h;
  if (auto g = args.get("gt")) c.job.ground_truth = *g;
  if (auto r = args.get("report")) c.report = *r;
  fit::InitOptions& init = c.job.init_options;
  if (auto k = args.get("strands"))
    init.strands = static_cast<std::size_t>(parse_count_in(*k, "strands", 1, 1'000'000));
  if (auto l = args.get("length"))
    init.length = static_cast<float>(parse_real_in(*l, "length", 0.005, 2.0));
  if (auto s = args.get("seed")) init.seed = parse_count_in(*s, "seed", 0, UINT64_MAX);
  fit::FitOptions& solver = c.job.solver;
  if (auto r = args.get("lr")) solver.learning_rate = parse_real_in(*r, "lr", 1e-7, 1.0);
  if (auto v = args.get("views-per-iteration"))
    solver.views_per_iteration =
        static_cast<int>(parse_count_in(*v, "views-per-iteration", 0, 100000));
  return c;
}

void print_progress(const fit::FitProgress& p, int every) {
  if (p.iteration % every != 0 && p.iteration != p.iterations) return;
  char line[512];
  std::snprintf(line, sizeof line,
                "iteration %d/%d: loss %.5g (orientation %.4g, mask %.4g, chamfer %.4g, volume "
                "%.4g, length %.3g, curvature %.3g), %.3f s/it\n",
                p.iteration, p.iterations, p.terms.total, p.terms.orientation, p.terms.mask,
                p.terms.chamfer, p.terms.volume, p.terms.length, p.terms.curvature, p.seconds);
  std::cout << line << std::flush;
}

double mean_of(const std::vector<double>& values) {
  double sum = 0;
  for (double v : values) sum += v;
  return values.empty() ? 0.0 : sum / static_cast<double>(values.size());
}

nlohmann::json fit_report(const FitCommand& c, const fit::FitSetup& setup,
                          const fit::FitResult& result, const std::vector<PrfScore>& before,
                          const std::vector<PrfScore>& after, double total_seconds) {
  nlohmann::json j;
  j["capture"] = c.job.capture.string();
  j["init"] = fit::init_method_name(c.job.init);
  j["strands"] = result.param.strand_count();
  j["points_per_strand"] = result.param.points;
  j["views"] = setup.problem.views.size();
  j["views_per_iteration"] = c.job.solver.views_per_iteration;
  j["iterations"] = nlohmann::json::array();
  for (std::size_t i = 0; i < result.history.size(); ++i)
    j["iterations"].push_back({{"iteration", i + 1},
                               {"seconds", result.seconds[i]},
                               {"loss", terms_json(result.history[i])}});
  j["final_loss"] = terms_json(result.final_terms);
  j["seconds_per_iteration"] = mean_of(result.seconds);
  j["total_seconds"] = total_seconds;
  if (setup.truth) {
    j["ground_truth"] = setup.truth_path.string();
    j["initial_metrics"] = prf_table_json(before);
    j["metrics"] = prf_table_json(after);
  }
  return j;
}

int execute_fit(const FitCommand& c) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto since = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const fit::FitSetup setup = fit::prepare_fit(c.job);
  for (const std::string& note : setup.notes) std::cout << "note: " << note << "\n";
  char line[512];
  std::snprintf(line, sizeof line, "%s: %zu views, %s surface, %lld chamfer targets (%.1f s)\n",
                c.job.capture.string().c_str(), setup.problem.views.size(), setup.surface.c_str(),
                static_cast<long long>(setup.problem.surface_samples.rows()), since());
  std::cout << line;
  std::snprintf(line, sizeof line, "init %s: %zu strands of %d points (%.1f s)\n",
                fit::init_method_name(c.job.init), setup.initial.strand_count(),
                setup.initial.points, since());
  std::cout << line;
  std::vector<PrfScore> before, after;
  if (setup.truth) {
    before = strand_prf(fit::param_to_strands(setup.initial), *setup.truth);
    std::cout << "initial: " << prf_line(before) << "\n";
  }
  const int every = std::max(1, c.job.solver.iterations / 10);
  const fit::FitResult result =
      fit::run_fit(setup.problem, setup.initial, c.job.solver, [&](const fit::FitProgress& p) {
        print_progress(p, every);
        return true;
      });
  const StrandSetData fitted = fit::param_to_strands(result.param);
  write_strands(c.out, fitted);
  std::snprintf(line, sizeof line,
                "wrote %s (%zu strands, %zu points; %d iterations, %.3f s/it, %.1f s in all)\n",
                c.out.string().c_str(), fitted.strand_count(), fitted.point_count(),
                static_cast<int>(result.seconds.size()), mean_of(result.seconds), since());
  std::cout << line;
  if (setup.truth) {
    after = strand_prf(fitted, *setup.truth);
    std::cout << "final: " << prf_line(after) << "\n";
  }
  if (c.report) {
    const nlohmann::json j = fit_report(c, setup, result, before, after, since());
    write_file_atomic(*c.report, j.dump(2) + "\n");
    std::cout << "wrote " << c.report->string() << "\n";
  }
  return 0;
}

}  // namespace

const Subcommand& fit_subcommand() {
  // The defaults shown are the pipeline's own (fit::FitJobOptions), the only place they are set.
  static const fit::FitJobOptions d;
  static const Subcommand command = make_subcommand<FitCommand>(
      "fit", kFitSummary, kFitUsage,
      {
          {"capture", "DIR", "capture folder (docs/capture-folder.md)"},
          {"mesh", "M",
           "scan or imported hair mesh (.ply .obj); default: visual hull of the masks"},
          {"head", "M",
           "head mesh instead of the folder's head.obj: labelled (.ply with 'label') as it is, "
           "else aligned to the capture and its scalp labelled from the masks; without either "
           "the template bust is fitted to the capture"},
          {"init", "NAME", "groom (generic groom) or grow (follow the maps in the volume)",
           fit::init_method_name(d.init)},
          {"iterations", "N", "Adam iterations", std::to_string(d.solver.iterations)},
          {"out", "FILE", "fitted strands (.hair .data .bin .ply .obj)"},
          {"gt", "GT",
           "ground-truth strands for P/R/F before and after the fit; default: the capture's "
           "strands.hair, in its units and up axis, when it has one"},
          {"report", "FILE.json", "loss per term and seconds per iteration, metrics with a truth"},
          {"strands", "K", "number of strands", std::to_string(d.init_options.strands)},
          {"length", "L", "initial strand length in metres", default_text(d.init_options.length)},
          {"lr", "R", "learning rate in segment lengths per step",
           default_text(d.solver.learning_rate)},
          {"views-per-iteration", "V", "views per iteration, cycling through all (0 = all)",
           std::to_string(d.solver.views_per_iteration)},
          {"seed", "S", "root sampling seed", std::to_string(d.init_options.seed)},
      },
      0, parse_fit_command, execute_fit);
  return command;
}

const std::vector<OptionSpec>& fit_options() {
  return fit_subcommand().options;
}

int run_fit(const std::vector<std::string>& words) {
  return run_subcommand(fit_subcommand(), words);
}

}  // namespace ss::cli
