// The scan report: JSON keys (with the truth's keys only when it was known) and the text lines.
#include "core/scan/scan_report.hpp"

#include <gtest/gtest.h>

namespace ss::scan {
namespace {

ScanReport sample(bool truth) {
  ScanReport r;
  r.eps_before_cm = 1.5;
  r.eps_after_cm = 0.4;
  r.eps_per_iteration_cm = {1.0, 0.6, 0.4};
  r.energy_per_iteration = {3, 2, 1};
  r.seconds_total = 6.5;
  r.seconds_per_stage = {{"average", 0.2}, {"register", 0.5}, {"refine", 3}, {"poisson", 2.8}};
  if (truth) {
    r.gt_mean_cm = 0.5;
    r.gt_p95_cm = 1.4;
    r.gt_hair_mean_cm = 0.7;
    r.gt_hair_p95_cm = 1.5;
    r.naive_gt_mean_cm = 0.6;
    r.naive_gt_p95_cm = 1.6;
    r.naive_gt_hair_mean_cm = 0.8;
    r.naive_gt_hair_p95_cm = 1.7;
  }
  return r;
}

TEST(ScanReport, JsonHoldsTheIssueKeys) {
  const nlohmann::json j = scan_report_json(sample(true));
  for (const char* key :
       {"eps_before_cm", "eps_after_cm", "eps_per_iteration_cm", "gt_mean_cm", "gt_p95_cm",
        "gt_hair_mean_cm", "naive_gt_hair_mean_cm", "seconds_total", "seconds_per_stage"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["eps_per_iteration_cm"].size(), 3u);
  EXPECT_DOUBLE_EQ(j["seconds_per_stage"]["refine"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(j["naive_gt_hair_mean_cm"].get<double>(), 0.8);
}

TEST(ScanReport, TruthKeysOnlyWithTruth) {
  const nlohmann::json j = scan_report_json(sample(false));
  EXPECT_FALSE(j.contains("gt_mean_cm"));
  EXPECT_FALSE(j.contains("naive_gt_hair_mean_cm"));
  EXPECT_TRUE(j["seconds_per_stage"].is_object());
}

TEST(ScanReport, TextNamesTheFigures) {
  const std::string t = scan_report_text(sample(true));
  EXPECT_NE(t.find("eps before 1.50 cm, after 0.40 cm"), std::string::npos) << t;
  EXPECT_NE(t.find("hair mean 0.70 cm"), std::string::npos) << t;
  EXPECT_NE(t.find("naive baseline"), std::string::npos) << t;
  EXPECT_NE(t.find("refine 3.00"), std::string::npos) << t;
}

}  // namespace
}  // namespace ss::scan
