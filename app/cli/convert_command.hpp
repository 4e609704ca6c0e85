#pragma once
// `strand-studio convert IN OUT [--scale S] [--up y|z] [--preset NAME]`: reads strands in any
// supported format, converts them to metres and y up, and writes them in the format of OUT's
// extension (strand formats, or glTF / USD scenes of one strand set) in the preset's units and
// axes (core/io/scene_export.hpp).
#include "app/cli/subcommand.hpp"

#include <string>
#include <vector>

namespace ss::cli {

// The declaration of convert for the subcommand table, and its options.
const Subcommand& convert_subcommand();
const std::vector<OptionSpec>& convert_options();
inline constexpr const char* kConvertUsage =
    "strand-studio convert IN OUT [--scale S] [--up y|z] [--preset NAME]";
inline constexpr const char* kConvertSummary =
    "convert strands between .hair, .data, .bin, .ply, .obj, glTF and USD";

// Runs convert on its words (without the program and subcommand names). Prints what was guessed
// about units and axes, then what was written. Returns 0 on success, 1 when reading or writing
// fails (a one-line error naming the file on stderr; OUT is never left partly written) and 2 on
// usage errors.
int run_convert(const std::vector<std::string>& args);

}  // namespace ss::cli
