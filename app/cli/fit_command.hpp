#pragma once
// `strand-studio fit --capture DIR [--mesh M] [--init groom|grow] --iterations N --out FILE
// [--gt GT] [--report FILE.json] [--strands K]`: fits strands rooted on the capture's scalp to
// its orientation maps, masks and hair surface (docs/fit.md) and writes them.
#include "app/cli/subcommand.hpp"

#include <string>
#include <vector>

namespace ss::cli {

// The declaration of fit for the subcommand table, and its options.
const Subcommand& fit_subcommand();
const std::vector<OptionSpec>& fit_options();
inline constexpr const char* kFitUsage =
    "strand-studio fit --capture DIR [--mesh M] [--init groom|grow] --iterations N --out FILE "
    "[--gt GT] [--report FILE.json] [--strands K]";
inline constexpr const char* kFitSummary =
    "fit strands to a capture's orientation maps, masks and hair surface (Adam, CPU)";

// Runs fit on its words (without the program and subcommand names). Views without orientation
// maps get them computed from their photos (noted on stdout). Progress lines go to stdout (about
// ten per run), the report (when asked) holds per iteration the loss of every term and the
// seconds, and with --gt the initial and final P/R/F tables in the form of `metrics --json`.
// Returns 0 on success, 1 when reading, fitting or writing fails (a one-line error naming the
// file on stderr; FILE is never left partly written) and 2 on usage errors.
int run_fit(const std::vector<std::string>& args);

}  // namespace ss::cli
