#pragma once
// Runs a subcommand's entry point in this process with its stdout and stderr captured.
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace ss::test {

struct Outcome {
  int code = 0;
  std::string out, err;
};

template <class Run>
Outcome run_captured(Run&& run, const std::vector<std::string>& args) {
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  Outcome r;
  r.code = run(args);
  r.out = testing::internal::GetCapturedStdout();
  r.err = testing::internal::GetCapturedStderr();
  return r;
}

}  // namespace ss::test
