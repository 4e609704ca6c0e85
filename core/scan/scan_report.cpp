#include "core/scan/scan_report.hpp"

#include <cstdio>

namespace ss::scan {

namespace {

void put(nlohmann::json& j, const char* key, const std::optional<double>& value) {
  if (value) j[key] = *value;
}

std::string fixed(double v, int digits = 2) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

nlohmann::json scan_report_json(const ScanReport& r) {
  nlohmann::json j;
  j["eps_before_cm"] = r.eps_before_cm;
  j["eps_after_cm"] = r.eps_after_cm;
  j["eps_per_iteration_cm"] = r.eps_per_iteration_cm;
  j["energy_per_iteration"] = r.energy_per_iteration;
  j["excluded_views"] = r.excluded_views;
  j["warnings"] = r.warnings;
  put(j, "gt_mean_cm", r.gt_mean_cm);
  put(j, "gt_p95_cm", r.gt_p95_cm);
  put(j, "gt_hair_mean_cm", r.gt_hair_mean_cm);
  put(j, "gt_hair_p95_cm", r.gt_hair_p95_cm);
  put(j, "naive_gt_mean_cm", r.naive_gt_mean_cm);
  put(j, "naive_gt_p95_cm", r.naive_gt_p95_cm);
  put(j, "naive_gt_hair_mean_cm", r.naive_gt_hair_mean_cm);
  put(j, "naive_gt_hair_p95_cm", r.naive_gt_hair_p95_cm);
  j["seconds_total"] = r.seconds_total;
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [stage, seconds] : r.seconds_per_stage) stages[stage] = seconds;
  j["seconds_per_stage"] = stages;
  return j;
}

std::string scan_report_text(const ScanReport& r) {
  std::string s = "eps before " + fixed(r.eps_before_cm) + " cm, after " + fixed(r.eps_after_cm) +
                  " cm (per iteration:";
  for (double e : r.eps_per_iteration_cm) s += " " + fixed(e);
  s += ")\n";
  if (r.gt_mean_cm) {
    s += "to the true surface: mean " + fixed(*r.gt_mean_cm) + " cm, p95 " + fixed(*r.gt_p95_cm) +
         " cm; hair mean " + fixed(r.gt_hair_mean_cm.value_or(0)) + " cm, p95 " +
         fixed(r.gt_hair_p95_cm.value_or(0)) + " cm\n";
    if (r.naive_gt_mean_cm)
      s += "naive baseline:      mean " + fixed(*r.naive_gt_mean_cm) + " cm, p95 " +
           fixed(*r.naive_gt_p95_cm) + " cm; hair mean " +
           fixed(r.naive_gt_hair_mean_cm.value_or(0)) + " cm, p95 " +
           fixed(r.naive_gt_hair_p95_cm.value_or(0)) + " cm\n";
  }
  s += "seconds " + fixed(r.seconds_total) + " (";
  for (std::size_t i = 0; i < r.seconds_per_stage.size(); ++i)
    s +=
        (i ? ", " : "") + r.seconds_per_stage[i].first + " " + fixed(r.seconds_per_stage[i].second);
  s += ")\n";
  if (!r.excluded_views.empty()) {
    s += "views left out:";
    for (int v : r.excluded_views) s += " " + std::to_string(v);
    s += "\n";
  }
  for (const std::string& w : r.warnings) s += "warning: " + w + "\n";
  return s;
}

}  // namespace ss::scan
