#pragma once
// `strand-studio groom (--project P | --demo STYLE | --mesh M --scalp-label L --guides G)
// --count K --out FILE`: grows K fibres on a scalp from guide curves and writes them in the
// format of FILE's extension.
#include "app/cli/subcommand.hpp"

#include <string>
#include <vector>

namespace ss::cli {

// The declaration of groom for the subcommand table, and its options.
const Subcommand& groom_subcommand();
const std::vector<OptionSpec>& groom_options();
inline constexpr const char* kGroomUsage =
    "strand-studio groom (--project P | --demo STYLE | --mesh M --scalp-label L --guides G) "
    "--count K --out FILE";
inline constexpr const char* kGroomSummary =
    "grow fibres on a scalp from guide curves (uniform blue-noise roots, k = 4 nearest guides)";

// Runs groom on its words (without the program and subcommand names). The source is a project
// (its first mesh with a labelled scalp and its guide set bound to it), the demo (its head and
// the 48 guides picked from its hairstyle), or a mesh file (.ply with per-vertex labels) plus
// a strand file of guides. Unless --no-contain is given, fibres are kept inside a hair volume
// built around the head from the demo's hairstyle, the project's first strand set, or else the
// fibres themselves (which then only keeps them out of the head); an open mesh skips this with
// a note. Prints the roots, guides, volume and inside fraction, then what was written. Returns
// 0 on success, 1 when reading, growing or writing fails (a one-line error naming the file on
// stderr; FILE is never left partly written) and 2 on usage errors.
int run_groom(const std::vector<std::string>& args);

}  // namespace ss::cli
