#pragma once
// `strand-studio synth-capture --out DIR [--views N] [--size WxH] [--style S] [--seed S]`: renders
// the demo head and hairstyle into a complete capture folder (docs/capture-folder.md) with its
// cameras, masks and ground-truth strands.
#include "app/cli/subcommand.hpp"

#include <string>
#include <vector>

namespace ss::cli {

// The declaration of synth-capture for the subcommand table, and its options.
const Subcommand& synth_capture_subcommand();
const std::vector<OptionSpec>& synth_capture_options();
inline constexpr const char* kSynthCaptureUsage =
    "strand-studio synth-capture --out DIR [--views N] [--size WxH] "
    "[--style straight|wavy|curly] [--seed S] [--strands N]";
inline constexpr const char* kSynthCaptureSummary =
    "render a synthetic capture folder (images, masks, COLMAP cameras, ground-truth strands)";

// Runs synth-capture on its words (without the program and subcommand names). Progress goes to
// stderr (one updating line on a terminal, otherwise a line every tenth of the work), the summary
// to stdout. Returns 0 on success, 1 when the capture cannot be written (a one-line error naming
// the file on stderr) and 2 on usage errors.
int run_synth_capture(const std::vector<std::string>& args);

}  // namespace ss::cli
