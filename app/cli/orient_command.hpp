#pragma once
// `strand-studio orient (--images DIR | --image FILE) [--masks DIR] --out DIR [--threads N]
// [--force] [--no-preview]`: orientation maps the Neural Haircut way for every photo of a folder
// (or one photo). For an input NAME.ext it writes OUT/orientation/NAME.png (bins in degrees),
// OUT/variance/NAME.tiff (32-bit float, rad^2) and, unless --no-preview, OUT/preview/NAME.png;
// the hair mask is MASKS/NAME.png (or NAME with any other image extension). Reading, computing
// and writing overlap (orientation_job.hpp). See docs/capture-folder.md.
#include "app/cli/subcommand.hpp"

#include <string>
#include <vector>

namespace ss::cli {

// The declaration of orient for the subcommand table, and its options.
const Subcommand& orient_subcommand();
const std::vector<OptionSpec>& orient_options();
inline constexpr const char* kOrientUsage =
    "strand-studio orient (--images DIR | --image FILE) [--masks DIR] --out DIR [--threads N] "
    "[--force] [--no-preview]";
inline constexpr const char* kOrientSummary =
    "orientation maps (180 Gabor filters) and their variance for photos of a capture";

// Runs orient on its words (without the program and subcommand names). A progress bar updates a
// single line on stderr when stderr is a terminal; each written image gets a line on stdout, each
// bad input (not an image, unreadable, truncated, mask of another size, two inputs with the same
// name, an output that cannot be written) an error line naming the file on stderr, and the batch
// goes on; a photo whose outputs cannot all be written keeps none of them. Inputs whose outputs
// (three, or two with --no-preview) exist are skipped unless --force. Returns 0 when every input
// succeeded or was skipped, 1 when any failed (or the output folder cannot be made) and 2 on usage
// errors.
int run_orient(const std::vector<std::string>& args);

}  // namespace ss::cli
