#pragma once
// The screenshot regression check shared by `snapshot --compare` and `compare --tolerance`: the
// options, the one-line verdict and the diff image (docs/screenshot-regression.md). The pixels
// are compared by ss::check_images, as the golden tests compare theirs.
#include "app/cli/args.hpp"
#include "app/cli/subcommand.hpp"
#include "core/io/image_compare.hpp"

#include <filesystem>
#include <string>

namespace ss::cli {

// Exit codes of a check, as diff(1) has them: 0 agrees, 1 differs, 2 anything went wrong.
inline constexpr int kImagesDiffer = 1;
inline constexpr int kCheckFailed = 2;

// llvmpipe renders the same snapshot bit for bit run after run (and for any LP_NUM_THREADS), so
// the defaults need not absorb noise; they are set to catch small changes: 8/255 is the golden
// tests' channel threshold, well under the 26-35 levels a brown strand stands out by from the
// default background, and 0.01 % is small enough that one 1-px strand moved by 2 px fails once it
// is 50 px long at 1280x720 (a move changes about twice the strand's length in pixels).
inline constexpr ImageTolerance kDefaultRegressionTolerance{8, 0.0001};

// The --tolerance and --diff options, declared once for both subcommands' tables.
OptionSpec tolerance_option();
OptionSpec diff_option(const std::string& help);

// "PIXEL[,AREA%]": PIXEL a channel difference in [0, 255], AREA a percentage in [0, 100] (the
// '%' optional, the default area when omitted). Throws UsageError naming --tolerance.
ImageTolerance parse_tolerance(const std::string& text);

struct RegressionOptions {
  std::filesystem::path golden;  // named in the verdict line
  ImageTolerance tolerance = kDefaultRegressionTolerance;
  std::filesystem::path diff;  // where the diff image goes, empty for none
  bool diff_on_failure_only = false;
};

// Throws CommandFailure(kCheckFailed) naming `golden_path` unless the golden is width x height:
// the sizes are checked before a long render as well as after it.
void require_golden_size(const Image8& golden, const std::filesystem::path& golden_path, int width,
                         int height);

// Checks `actual` against `golden`, prints "GOLDEN: <verdict>" and, when asked for, writes the
// diff image (differing pixels in red over a dim copy of the golden). Returns 0 or kImagesDiffer;
// pictures of different sizes throw as require_golden_size does.
int report_regression(const Image8& actual, const Image8& golden, const RegressionOptions& o);

// Runs `run`; any failure but a usage error (already exit 2) becomes CommandFailure(kCheckFailed)
// with the same message, so that exit code 1 means only "the pictures differ".
template <class Run>
int failures_as_check_failed(Run&& run) {
  try {
    return run();
  } catch (const UsageError&) {
    throw;
  } catch (const CommandFailure&) {
    throw;
  } catch (const std::exception& e) {
    throw CommandFailure(kCheckFailed, e.what());
  }
}

}  // namespace ss::cli
