#pragma once
// `strand-studio scan --in DIR --out MESH [--report FILE.json]`: the time-of-flight scan of
// seed 002 (docs/scan.md) from a capture folder (docs/scan-format.md) to one watertight mesh of
// body and hairstyle with hair / body labels.
#include "app/cli/subcommand.hpp"

#include <string>
#include <vector>

namespace ss::cli {

// The declaration of scan for the subcommand table.
const Subcommand& scan_subcommand();
const std::vector<OptionSpec>& scan_options();
inline constexpr const char* kScanUsage =
    "strand-studio scan --in DIR --out MESH [--report FILE.json] [--iterations N] [--depth D] "
    "[--no-baseline]";
inline constexpr const char* kScanSummary =
    "reconstruct body and hairstyle from a time-of-flight capture (average, register, refine, "
    "Poisson)";

// Runs scan on its words. Prints ε before and after each refinement iteration, the error to the
// true surface when the folder holds the simulator's truth (and the naive baseline's), and the
// time per stage; writes MESH (.ply with labels, or .obj) atomically and the report when asked.
// Returns 0 on success, 1 when reading, scanning or writing fails (one line naming the file or
// view on stderr) and 2 on usage errors.
int run_scan(const std::vector<std::string>& args);

}  // namespace ss::cli
