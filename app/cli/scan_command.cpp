#include "app/cli/scan_command.hpp"

#include "app/resources.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/mesh_file.hpp"
#include "core/scan/scan_job.hpp"
#include "core/scan/scan_report.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>

namespace ss::cli {

namespace {

namespace fs = std::filesystem;

struct ScanCommand {
  scan::ScanJobOptions job;
  fs::path out;
  std::optional<fs::path> report;
};

ScanCommand parse_scan(const Args& args) {
  ScanCommand c;
  if (!args.has("in")) throw UsageError("--in DIR is required");
  if (!args.has("out")) throw UsageError("--out MESH is required");
  c.job.folder = *args.get("in");
  c.out = *args.get("out");
  if (!is_mesh_write_file(c.out))
    throw UsageError("--out: " + c.out.string() + " is not .ply or .obj");
  if (auto r = args.get("report")) c.report = *r;
  scan::ScanOptions& o = c.job.scan;
  if (auto n = args.get("iterations"))
    o.max_refine_iterations = static_cast<int>(parse_count_in(*n, "--iterations", 0, 50));
  if (auto d = args.get("depth"))
    o.poisson_depth = static_cast<int>(parse_count_in(*d, "--depth", 5, 10));
  o.baseline = !args.has("no-baseline");
  return c;
}

// Prints the capture, the start of every stage and ε after every refinement iteration.
scan::ScanJobEvents printed_events() {
  const auto started = std::chrono::steady_clock::now();
  scan::ScanJobEvents events;
  events.on_loaded = [](const scan::TofCapture& capture) {
    std::printf("%zu views, %zu frames each%s\n", capture.views.size(),
                capture.views.front().frames.size(),
                capture.truth ? ", with the simulator's truth" : "");
  };
  events.on_stage = [started](const std::string& stage, double fraction) {
    if (fraction != 0) return;
    std::printf("%7.2f s  %s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(),
                stage.c_str());
    std::fflush(stdout);
  };
  events.on_iteration = [](const std::vector<double>& eps) {
    std::printf("refinement %zu: eps %.3f cm\n", eps.size(), eps.back());
    std::fflush(stdout);
  };
  return events;
}

int scan_capture(const ScanCommand& c) {
  scan::ScanJobOptions job = c.job;
  job.scan.poisson_helper = poisson_helper_path();
  const scan::ScanResult result = scan::run_scan_job(job, nullptr, printed_events());
  write_mesh_file(c.out, result.mesh);
  std::printf("mesh: %zu vertices, %zu faces (%zu hair vertices) -> %s\n",
              result.mesh.mesh.n_vertices(), result.mesh.mesh.n_faces(),
              result.mesh.count_label(RegionLabel::Hair), c.out.string().c_str());
  std::cout << scan::scan_report_text(result.report);
  if (c.report) write_file_atomic(*c.report, scan::scan_report_json(result.report).dump(2) + "\n");
  return 0;
}

}  // namespace

const Subcommand& scan_subcommand() {
  static const Subcommand command = make_subcommand<ScanCommand>(
      "scan", kScanSummary, kScanUsage,
      {{"in", "DIR", "time-of-flight capture folder (docs/scan-format.md), e.g. from tof-sim"},
       {"out", "MESH", "the reconstructed mesh (.ply keeps the hair / body labels, or .obj)"},
       {"report", "FILE", "also write the figures as JSON (docs/scan.md lists the keys)"},
       {"iterations", "N", "most refinement iterations of the energy and ICP",
        std::to_string(scan::ScanOptions{}.max_refine_iterations)},
       {"depth", "D", "Poisson octree depth, 5..10",
        std::to_string(scan::ScanOptions{}.poisson_depth)},
       {"no-baseline", "", "skip the naive baseline's reconstruction (only run with a truth)"}},
      0, parse_scan, scan_capture);
  return command;
}

const std::vector<OptionSpec>& scan_options() {
  return scan_subcommand().options;
}

int run_scan(const std::vector<std::string>& words) {
  return run_subcommand(scan_subcommand(), words);
}

}  // namespace ss::cli
