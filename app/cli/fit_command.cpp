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

const std::vector<OptionSpec>& fit_options() {
  static const std::vector<OptionSpec> options = {
      {"capture", "DIR", "capture folder (docs/capture-folder.md)"},
      {"mesh", "M", "scan or imported hair mesh (.ply .obj); default: visual hull of the masks"},
      {"head", "M", "labelled head mesh (.ply with 'label') instead of the folder's head.obj"},
      {"init", "NAME", "groom (generic groom, default) or grow (follow the maps in the volume)"},
      {"iterations", "N", "Adam iterations"},
      {"out", "FILE", "fitted strands (.hair .data .bin .ply .obj)"},
      {"gt", "GT", "ground-truth strands: P/R/F before and after the fit"},
      {"report", "FILE.json", "loss per term and seconds per iteration, metrics with --gt"},
      {"strands", "K", "number of strands (default 10000)"},
      {"length", "L", "initial strand length in metres (default 0.25)"},
      {"lr", "R", "learning rate in segment lengths per step (default 3e-2)"},
      {"views-per-iteration", "V", "views per iteration, cycling through all (default 8, 0 = all)"},
      {"seed", "S", "root sampling seed (default 1)"},
      {"help", "", "show this help"}};
  return options;
}

int run_fit(const std::vector<std::string>& words) {
  fs::path capture_dir, out;
  std::optional<std::string> mesh, head, gt, report;
  std::string init = "groom";
  int iterations = 0;
  fit::InitOptions init_options;
  fit::FitOptions fit_options_;
  try {
    const Args args(words, fit_options(), 0);
    if (args.has("help")) {
      std::cout << "usage: " << kFitUsage << "\n\n"
                << kFitSummary << "\n\noptions:\n"
                << options_help(fit_options());
      return 0;
    }
    const auto c = args.get("capture");
    if (!c) throw UsageError("--capture DIR is required");
    capture_dir = *c;
    const auto o = args.get("out");
    if (!o) throw UsageError("--out FILE is required");
    out = *o;
    if (!is_strand_file(out))
      throw UsageError(out.string() +
                       ": unknown strand file extension (.hair, .data, .bin, .ply, .obj)");
    const auto n = args.get("iterations");
    if (!n) throw UsageError("--iterations N is required");
    iterations = static_cast<int>(parse_count_in(*n, "iterations", 0, 10'000'000));
    if (auto i = args.get("init")) init = *i;
    if (init != "groom" && init != "grow")
      throw UsageError("--init: unknown initialisation '" + init + "' (groom, grow)");
    mesh = args.get("mesh");
    head = args.get("head");
    gt = args.get("gt");
    report = args.get("report");
    if (auto k = args.get("strands"))
      init_options.strands = static_cast<std::size_t>(parse_count_in(*k, "strands", 1, 1'000'000));
    if (auto l = args.get("length"))
      init_options.length = static_cast<float>(parse_real_in(*l, "length", 0.005, 2.0));
    if (auto r = args.get("lr")) fit_options_.learning_rate = parse_real_in(*r, "lr", 1e-7, 1.0);
    if (auto s = args.get("seed")) init_options.seed = parse_count_in(*s, "seed", 0, UINT64_MAX);
    fit_options_.iterations = iterations;
    fit_options_.views_per_iteration = 8;
    if (auto v = args.get("views-per-iteration"))
      fit_options_.views_per_iteration =
          static_cast<int>(parse_count_in(*v, "views-per-iteration", 0, 100000));
  } catch (const UsageError& e) {
    std::cerr << "strand-studio fit: " << e.what() << " (see --help)\n";
    return 2;
  }

  try {
    const auto t0 = std::chrono::steady_clock::now();
    const auto since = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    fit::FitCaptureOptions capture_options;
    if (head) capture_options.head_mesh = *head;
    const fit::FitCapture capture = fit::load_fit_capture(capture_dir, capture_options);
    for (const std::string& note : capture.notes) std::cout << "note: " << note << "\n";
    std::optional<MeshData> hair_mesh;
    if (mesh) hair_mesh = read_mesh_file(*mesh);
    const fit::FitProblem problem =
        fit::build_fit_problem(capture.views, *capture.head, hair_mesh ? &*hair_mesh : nullptr);
    char line[512];
    std::snprintf(line, sizeof line, "%s: %zu views, %s surface, %lld chamfer targets (%.1f s)\n",
                  capture_dir.string().c_str(), problem.views.size(),
                  mesh ? mesh->c_str() : "visual-hull",
                  static_cast<long long>(problem.surface_samples.rows()), since());
    std::cout << line;

    const fit::StrandParam initial = init == "grow"
                                         ? fit::init_grow(problem, *capture.head, init_options)
                                         : fit::init_groom(*capture.head, init_options);
    std::snprintf(line, sizeof line, "init %s: %zu strands of %d points (%.1f s)\n", init.c_str(),
                  initial.strand_count(), initial.points, since());
    std::cout << line;

    std::optional<StrandSetData> truth;
    std::vector<PrfScore> before;
    if (gt) {
      std::string note;
      StrandImportOptions import;
      std::error_code ec;
      if (!capture.ground_truth.empty() && fs::equivalent(*gt, capture.ground_truth, ec)) {
        import.scale = static_cast<float>(capture.scale);
        import.up = capture.up;
      }
      truth = read_strands(*gt, import, &note);
      if (!note.empty()) std::cout << *gt << ": " << note << "\n";
      if (truth->strand_count() == 0) throw std::runtime_error(*gt + ": no strands");
      before = strand_prf(fit::param_to_strands(initial), *truth);
      std::cout << "initial: " << prf_line(before) << "\n";
    }

    const int every = std::max(1, iterations / 10);
    const fit::FitResult result =
        fit::run_fit(problem, initial, fit_options_, [&](const fit::FitProgress& p) {
          if (p.iteration % every == 0 || p.iteration == p.iterations) {
            std::snprintf(line, sizeof line,
                          "iteration %d/%d: loss %.5g (orientation %.4g, mask %.4g, chamfer "
                          "%.4g, volume %.4g, length %.3g, curvature %.3g), %.3f s/it\n",
                          p.iteration, p.iterations, p.terms.total, p.terms.orientation,
                          p.terms.mask, p.terms.chamfer, p.terms.volume, p.terms.length,
                          p.terms.curvature, p.seconds);
            std::cout << line << std::flush;
          }
          return true;
        });
    const StrandSetData fitted = fit::param_to_strands(result.param);
    write_strands(out, fitted);
    double mean_seconds = 0;
    for (double s : result.seconds) mean_seconds += s;
    if (!result.seconds.empty()) mean_seconds /= static_cast<double>(result.seconds.size());
    std::snprintf(line, sizeof line,
                  "wrote %s (%zu strands, %zu points; %d iterations, %.3f s/it, "
                  "%.1f s in all)\n",
                  out.string().c_str(), fitted.strand_count(), fitted.point_count(),
                  static_cast<int>(result.seconds.size()), mean_seconds, since());
    std::cout << line;
    std::vector<PrfScore> after;
    if (truth) {
      after = strand_prf(fitted, *truth);
      std::cout << "final: " << prf_line(after) << "\n";
    }
    if (report) {
      nlohmann::json j;
      j["capture"] = capture_dir.string();
      j["init"] = init;
      j["strands"] = fitted.strand_count();
      j["points_per_strand"] = result.param.points;
      j["views"] = problem.views.size();
      j["views_per_iteration"] = fit_options_.views_per_iteration;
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
      write_file_atomic(*report, j.dump(2) + "\n");
      std::cout << "wrote " << *report << "\n";
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "strand-studio fit: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace ss::cli
