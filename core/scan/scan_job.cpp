#include "core/scan/scan_job.hpp"

#include "core/scan/tof_capture_io.hpp"

namespace ss::scan {

const std::vector<std::pair<std::string, double>>& scan_stage_shares() {
  static const std::vector<std::pair<std::string, double>> shares = {
      {"average", 0.05}, {"register", 0.10}, {"refine", 0.50},
      {"poisson", 0.25}, {"evaluate", 0.03}, {"baseline", 0.07}};
  return shares;
}

namespace {

double job_fraction(const std::string& stage, double fraction) {
  double before = 0;
  for (const auto& [name, share] : scan_stage_shares()) {
    if (name == stage) return before + share * fraction;
    before += share;
  }
  return before;
}

}  // namespace

ScanResult run_scan_job(const ScanJobOptions& options, JobProgress* progress,
                        const ScanJobEvents& events) {
  set_job_status(progress, "reading the capture");
  const TofCapture capture = load_tof_capture(options.folder);
  throw_if_cancelled(progress);
  if (events.on_loaded) events.on_loaded(capture);
  ScanProgress p;
  p.cancel = progress ? progress->cancel_flag() : nullptr;
  p.on_progress = [&](const std::string& stage, double fraction) {
    set_job_fraction(progress, job_fraction(stage, fraction));
    set_job_status(progress, stage);
    if (events.on_stage) events.on_stage(stage, fraction);
  };
  p.on_iteration = events.on_iteration;
  try {
    return run_scan(capture, options.scan, &p);
  } catch (const ScanCancelled&) {
    throw JobCancelled();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(options.folder.string() + ": " + e.what());
  }
}

}  // namespace ss::scan
