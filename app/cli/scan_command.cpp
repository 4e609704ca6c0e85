#include "app/cli/scan_command.hpp"

#include "app/resources.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/mesh_file.hpp"
#include "core/scan/scan_pipeline.hpp"
#include "core/scan/scan_report.hpp"
#include "core/scan/tof_capture_io.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>

namespace ss::cli {

namespace fs = std::filesystem;

const std::vector<OptionSpec>& scan_options() {
  static const std::vector<OptionSpec> options = {
      {"in", "DIR", "time-of-flight capture folder (docs/scan-format.md), e.g. from tof-sim"},
      {"out", "MESH", "the reconstructed mesh (.ply keeps the hair / body labels, or .obj)"},
      {"report", "FILE", "also write the figures as JSON (docs/scan.md lists the keys)"},
      {"iterations", "N", "most refinement iterations of the energy and ICP (default 7)"},
      {"depth", "D", "Poisson octree depth, 5..10 (default 8)"},
      {"no-baseline", "", "skip the naive baseline's reconstruction (only run with a truth)"},
      {"help", "", "show this help"}};
  return options;
}

int run_scan(const std::vector<std::string>& words) {
  fs::path in, out;
  std::optional<fs::path> report_path;
  scan::ScanOptions options;
  try {
    const Args args(words, scan_options());
    if (args.has("help")) {
      std::cout << "usage: " << kScanUsage << "\n\n"
                << kScanSummary << "\n\noptions:\n"
                << options_help(scan_options());
      return 0;
    }
    if (!args.has("in")) throw UsageError("--in DIR is required");
    if (!args.has("out")) throw UsageError("--out MESH is required");
    in = *args.get("in");
    out = *args.get("out");
    if (!is_mesh_file(out)) throw UsageError("--out: " + out.string() + " is not .ply or .obj");
    if (auto r = args.get("report")) report_path = *r;
    if (auto n = args.get("iterations"))
      options.max_refine_iterations = static_cast<int>(parse_count_in(*n, "--iterations", 0, 50));
    if (auto d = args.get("depth"))
      options.poisson_depth = static_cast<int>(parse_count_in(*d, "--depth", 5, 10));
    options.baseline = !args.has("no-baseline");
  } catch (const UsageError& e) {
    std::cerr << "strand-studio scan: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    options.poisson_helper = poisson_helper_path();
    const scan::TofCapture capture = scan::load_tof_capture(in);
    std::printf("%zu views, %zu frames each%s\n", capture.views.size(),
                capture.views.front().frames.size(),
                capture.truth ? ", with the simulator's truth" : "");
    scan::ScanProgress progress;
    const auto started = std::chrono::steady_clock::now();
    progress.on_progress = [&](const std::string& stage, double fraction) {
      if (fraction != 0) return;
      std::printf("%7.2f s  %s\n",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(),
                  stage.c_str());
      std::fflush(stdout);
    };
    progress.on_iteration = [](const std::vector<double>& eps) {
      std::printf("refinement %zu: eps %.3f cm\n", eps.size(), eps.back());
      std::fflush(stdout);
    };
    scan::ScanResult result;
    try {
      result = scan::run_scan(capture, options, &progress);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(in.string() + ": " + e.what());
    }
    write_mesh_file(out, result.mesh);
    std::printf("mesh: %zu vertices, %zu faces (%zu hair vertices) -> %s\n",
                result.mesh.mesh.n_vertices(), result.mesh.mesh.n_faces(),
                result.mesh.count_label(RegionLabel::Hair), out.string().c_str());
    std::cout << scan::scan_report_text(result.report);
    if (report_path)
      write_file_atomic(*report_path, scan::scan_report_json(result.report).dump(2) + "\n");
  } catch (const std::exception& e) {
    std::cerr << "strand-studio scan: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace ss::cli
