#pragma once
// The scan job: a time-of-flight capture folder (docs/scan-format.md) read and taken through
// every stage of run_scan (scan_pipeline.hpp) to one labelled mesh. The scan command and the Scan
// workspace both run it.
#include "core/jobs/job_progress.hpp"
#include "core/scan/scan_pipeline.hpp"

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace ss::scan {

struct ScanJobOptions {
  std::filesystem::path folder;  // the capture folder
  // Stage settings, as ScanOptions documents them: at most 7 refinement iterations, Poisson depth
  // 8, the naive baseline reconstructed when the capture holds the truth. scan.poisson_helper
  // must name the strand-studio-poisson executable.
  ScanOptions scan;
};

// What the job has done so far, for whoever shows it live. Every member may be empty; all are
// called from the job's thread.
struct ScanJobEvents {
  std::function<void(const TofCapture& capture)> on_loaded;  // read, before the first stage
  // Stage names as in scan_pipeline.hpp; fraction of that stage in [0, 1], 0 when it starts.
  std::function<void(const std::string& stage, double fraction)> on_stage;
  // After every refinement iteration: ε in centimetres after each iteration so far.
  std::function<void(const std::vector<double>& eps_cm)> on_iteration;
};

// The share of the whole job taken by each stage, in stage order, for a progress bar.
const std::vector<std::pair<std::string, double>>& scan_stage_shares();

// Reads options.folder and scans it. `progress` (may be null) gets the fraction of the whole job
// (scan_stage_shares) and the stage name as status; when it is cancelled the job throws
// JobCancelled. Throws FileError for a folder that cannot be read, std::runtime_error starting
// with the folder for views run_scan refuses (no foreground, inconsistent sizes), and
// std::runtime_error when fewer than two views register or the Poisson helper fails.
ScanResult run_scan_job(const ScanJobOptions& options, JobProgress* progress = nullptr,
                        const ScanJobEvents& events = {});

}  // namespace ss::scan
