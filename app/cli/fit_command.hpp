#pragma once
// `strand-studio fit --capture DIR [--mesh M] [--init groom|grow] [--iterations N] --out FILE
// [--gt GT] [--report FILE.json] [--strands K]`: fits strands rooted on the capture's scalp to
// its orientation maps, masks and hair surface (docs/fit.md) and writes them. The set-up is
// fit::prepare_fit, as in the studio's Fit workspace, with its defaults.
#include "app/cli/subcommand.hpp"

#include <string>
#include <vector>

namespace ss::cli {

// The declaration of fit for the subcommand table, and its options.
const Subcommand& fit_subcommand();
const std::vector<OptionSpec>& fit_options();
inline constexpr const char* kFitUsage =
    "strand-studio fit --capture DIR [--mesh M] [--init groom|grow] [--iterations N] --out FILE "
    "[--gt GT] [--report FILE.json] [--strands K]";
inline constexpr const char* kFitSummary =
    "fit strands to a capture's orientation maps, masks and hair surface (Adam, CPU)";

// Runs fit on its words (without the program and subcommand names). Views without orientation
// maps get them computed from their photos (noted on stdout). With a ground truth (--gt, or the
// capture's own strands.hair) P/R/F are printed before and after. Progress lines go to stdout
// (about ten per run), the report (when asked) holds per iteration the loss of every term and the
// seconds, and with a ground truth the initial and final P/R/F tables as `metrics --json` has them.
// Returns 0 on success, 1 when reading, fitting or writing fails (a one-line error naming the
// file on stderr; FILE is never left partly written) and 2 on usage errors.
int run_fit(const std::vector<std::string>& args);

}  // namespace ss::cli
