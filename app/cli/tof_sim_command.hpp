#pragma once
// `strand-studio tof-sim --out DIR [--seed S] [--views N] [--frames N] [--style S]`: simulates a
// time-of-flight scan of the demo bust turning in front of one depth camera and writes it as a
// TOF capture folder (docs/scan-format.md) with its ground truth.
#include "app/cli/subcommand.hpp"

#include <string>
#include <vector>

namespace ss::cli {

// The declaration of tof-sim for the subcommand table, and its options.
const Subcommand& tof_sim_subcommand();
const std::vector<OptionSpec>& tof_sim_options();
inline constexpr const char* kTofSimUsage =
    "strand-studio tof-sim --out DIR [--seed S] [--views N] [--frames N] "
    "[--style straight|wavy|curly]";
inline constexpr const char* kTofSimSummary =
    "simulate a time-of-flight scan (depth + amplitude frames per view, ground truth)";

// Runs tof-sim on its words (without the program and subcommand names). The summary goes to
// stdout. Returns 0 on success, 1 when the scan cannot be simulated or written (a one-line error
// naming the file on stderr) and 2 on usage errors.
int run_tof_sim(const std::vector<std::string>& args);

}  // namespace ss::cli
