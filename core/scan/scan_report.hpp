#pragma once
// A scan's report as JSON (the `scan --report` file, docs/scan.md) and as lines of text.
#include "core/scan/scan_pipeline.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace ss::scan {

// Keys: eps_before_cm, eps_after_cm, eps_per_iteration_cm, energy_per_iteration,
// excluded_views, warnings, seconds_total, seconds_per_stage (object, stage -> seconds) and,
// when the truth was known, gt_mean_cm, gt_p95_cm, gt_hair_mean_cm, gt_hair_p95_cm and the same
// with the prefix naive_ for the baseline (when it was run).
nlohmann::json scan_report_json(const ScanReport& report);

// The report as a few human-readable lines, each ending in '\n'.
std::string scan_report_text(const ScanReport& report);

}  // namespace ss::scan
