// The scan job's set-up as the scan command and the Scan workspace run it (the stages themselves
// are tested by test_scan_pipeline).
#include <gtest/gtest.h>

#include "core/scan/scan_job.hpp"

namespace ss::scan {
namespace {

TEST(ScanJob, StageSharesCoverTheWholeJobInStageOrder) {
  double sum = 0;
  for (const auto& [stage, share] : scan_stage_shares()) sum += share;
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_EQ(scan_stage_shares().front().first, "average");
}

TEST(ScanJob, AFolderThatIsNoCaptureIsNamedAndNothingIsReported) {
  ScanJobOptions options;
  options.folder = "/nonexistent/tof";
  bool loaded = false;
  ScanJobEvents events;
  events.on_loaded = [&](const TofCapture&) { loaded = true; };
  JobProgress progress;
  try {
    run_scan_job(options, &progress, events);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/tof"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(loaded);
  EXPECT_EQ(progress.status(), "reading the capture");
}

}  // namespace
}  // namespace ss::scan
