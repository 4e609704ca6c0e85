#include "app/cli/fit_command.hpp"

#include "core/fit/fit_capture.hpp"
#include "core/fit/fit_init.hpp"
#include "core/fit/fit_problem.hpp"
#include "core/fit/fit_solver.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/mesh_file.hpp"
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

struct FitCommand {
  fs::path capture_dir, out;
  std::optional<std::string> mesh, head, gt, report;
  std::string init = "groom";
  int iterations = 0;
  fit::InitOptions init_options;
  fit::FitOptions solver;
};

FitCommand parse_fit(const Args& args) {
  FitCommand c;
  const auto dir = args.get("capture");
  if (!dir) throw UsageError("--capture DIR is required");
  c.capture_dir = *dir;
  const auto o = args.get("out");
  if (!o) throw UsageError("--out FILE is required");
  c.out = *o;
  if (!is_strand_file(c.out))
    throw UsageError(c.out.string() +
                     ": unknown strand file extension (.hair, .data, .bin, .ply, .obj)");
  const auto n = args.get("iterations");
  if (!n) throw UsageError("--iterations N is required");
  c.iterations = static_cast<int>(parse_count_in(*n, "iterations", 0, 10'000'000));
  if (auto i = args.get("init")) c.init = *i;
  if (c.init != "groom" && c.init != "grow")
    throw UsageError("--init: unknown initialisation '" + c.init + "' (groom, grow)");
  c.mesh = args.get("mesh");
  c.head = args.get("head");
  c.gt = args.get("gt");
  c.report = args.get("report");
  if (auto k = args.get("strands"))
    c.init_options.strands = static_cast<std::size_t>(parse_count_in(*k, "strands", 1, 1'000'000));
  if (auto l = args.get("length"))
    c.init_options.length = static_cast<float>(parse_real_in(*l, "length", 0.005, 2.0));
  if (auto r = args.get("lr")) c.solver.learning_rate = parse_real_in(*r, "lr", 1e-7, 1.0);
  if (auto s = args.get("seed")) c.init_options.seed = parse_count_in(*s, "seed", 0, UINT64_MAX);
  c.solver.iterations = c.iterations;
  c.solver.views_per_iteration = 8;
  if (auto v = args.get("views-per-iteration"))
    c.solver.views_per_iteration =
        static_cast<int>(parse_count_in(*v, "views-per-iteration", 0, 100000));
  return c;
}

int fit_capture(const FitCommand& c) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto since = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  fit::FitCaptureOptions capture_options;
  if (c.head) capture_options.head_mesh = *c.head;
  const fit::FitCapture capture = fit::load_fit_capture(c.capture_dir, capture_options);
  for (const std::string& note : capture.notes) std::cout << "note: " << note << "\n";
  std::optional<MeshData> hair_mesh;
  if (c.mesh) hair_mesh = read_mesh_file(*c.mesh);
  const fit::FitProblem problem =
      fit::build_fit_problem(capture.views, *capture.head, hair_mesh ? &*hair_mesh : nullptr);
  char line[512];
  std::snprintf(line, sizeof line, "%s: %zu views, %s surface, %lld chamfer targets (%.1f s)\n",
                c.capture_dir.string().c_str(), problem.views.size(),
                c.mesh ? c.mesh->c_str() : "visual-hull",
                static_cast<long long>(problem.surface_samples.rows()), since());
  std::cout << line;

  const fit::StrandParam initial = c.init == "grow"
                                       ? fit::init_grow(problem, *capture.head, c.init_options)
                                       : fit::init_groom(*capture.head, c.init_options);
  std::snprintf(line, sizeof line, "init %s: %zu strands of %d points (%.1f s)\n", c.init.c_str(),
                initial.strand_count(), initial.points, since());
  std::cout << line;

  std::optional<StrandSetData> truth;
  std::vector<PrfScore> before;
  if (c.gt) {
    std::string note;
    StrandImportOptions import;
    std::error_code ec;
    if (!capture.ground_truth.empty() && fs::equivalent(*c.gt, capture.ground_truth, ec)) {
      import.scale = static_cast<float>(capture.scale);
      import.up = capture.up;
    }
    truth = read_strands(*c.gt, import, &note);
    if (!note.empty()) std::cout << *c.gt << ": " << note << "\n";
    if (truth->strand_count() == 0) throw std::runtime_error(*c.gt + ": no strands");
    before = strand_prf(fit::param_to_strands(initial), *truth);
    std::cout << "initial: " << prf_line(before) << "\n";
  }

  const int every = std::max(1, c.iterations / 10);
  const fit::FitResult result =
      fit::run_fit(problem, initial, c.solver, [&](const fit::FitProgress& p) {
        if (p.iteration % every == 0 || p.iteration == p.iterations) {
          std::snprintf(line, sizeof line,
                        "iteration %d/%d: loss %.5g (orientation %.4g, mask %.4g, chamfer "
                        "%.4g, volume %.4g, length %.3g, curvature %.3g), %.3f s/it\n",
                        p.iteration, p.iterations, p.terms.total, p.terms.orientation, p.terms.mask,
                        p.terms.chamfer, p.terms.volume, p.terms.length, p.terms.curvature,
                        p.seconds);
          std::cout << line << std::flush;
        }
        return true;
      });
  const StrandSetData fitted = fit::param_to_strands(result.param);
  write_strands(c.out, fitted);
  double mean_seconds = 0;
  for (double s : result.seconds) mean_seconds += s;
  if (!result.seconds.empty()) mean_seconds /= static_cast<double>(result.seconds.size());
  std::snprintf(line, sizeof line,
                "wrote %s (%zu strands, %zu points; %d iterations, %.3f s/it, "
                "%.1f s in all)\n",
                c.out.string().c_str(), fitted.strand_count(), fitted.point_count(),
                static_cast<int>(result.seconds.size()), mean_seconds, since());
  std::cout << line;
  std::vector<PrfScore> after;
  if (truth) {
    after = strand_prf(fitted, *truth);
    std::cout << "final: " << prf_line(after) << "\n";
  }
  if (c.report) {
    nlohmann::json j;
    j["capture"] = c.capture_dir.string();
    j["init"] = c.init;
    j["strands"] = fitted.strand_count();
    j["points_per_strand"] = result.param.points;
    j["views"] = problem.views.size();
    j["views_per_iteration"] = c.solver.views_per_iteration;
    j["iterations"] = nlohmann::json::array();
    for (std::size_t i = 0; i < result.history.size(); ++i)
      j["iterations"].push_back({{"iteration", i + 1},
                                 {"seconds", result.seconds[i]},
                                 {"loss", terms_json(result.history[i])}});
    j["final_loss"] = terms_json(result.final_terms);
    j["seconds_per_iteration"] = mean_seconds;
    j["total_seconds"] = since();
    if (truth) {
      j["initial_metrics"] = prf_table_json(before);
      j["metrics"] = prf_table_json(after);
    }
    write_file_atomic(*c.report, j.dump(2) + "\n");
    std::cout << "wrote " << *c.report << "\n";
  }
  return 0;
}

}  // namespace

const Subcommand& fit_subcommand() {
  static const Subcommand command = make_subcommand<FitCommand>(
      "fit", kFitSummary, kFitUsage,
      {
          {"capture", "DIR", "capture folder (docs/capture-folder.md)"},
          {"mesh", "M",
           "scan or imported hair mesh (.ply .obj); default: visual hull of the masks"},
          {"head", "M", "labelled head mesh (.ply with 'label') instead of the folder's head.obj"},
          {"init", "NAME",
           "groom (generic groom, default) or grow (follow the maps in the volume)"},
          {"iterations", "N", "Adam iterations"},
          {"out", "FILE", "fitted strands (.hair .data .bin .ply .obj)"},
          {"gt", "GT", "ground-truth strands: P/R/F before and after the fit"},
          {"report", "FILE.json", "loss per term and seconds per iteration, metrics with --gt"},
          {"strands", "K", "number of strands", "10000"},
          {"length", "L", "initial strand length in metres", "0.25"},
          {"lr", "R", "learning rate in segment lengths per step", "3e-2"},
          {"views-per-iteration", "V", "views per iteration, cycling through all", "8, 0 = all"},
          {"seed", "S", "root sampling seed", "1"},
      },
      0, parse_fit, fit_capture);
  return command;
}

const std::vector<OptionSpec>& fit_options() {
  return fit_subcommand().options;
}

int run_fit(const std::vector<std::string>& words) {
  return run_subcommand(fit_subcommand(), words);
}

}  // namespace ss::cli
