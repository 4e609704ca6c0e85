#pragma once
// `strand-studio head --capture DIR [--mesh M] --out head.ply`: the scalp-labelled head of a
// capture (core/fit/capture_head.hpp): the given mesh, else the folder's head.obj, aligned to the
// capture's visual hull, or without either the template bust fitted to it; the scalp labelled
// from the hair masks. Writes a PLY with a per-vertex label, loadable wherever a head is taken.
#include "app/cli/subcommand.hpp"

namespace ss::cli {

// The declaration of head for the subcommand table.
const Subcommand& head_subcommand();
inline constexpr const char* kHeadUsage =
    "strand-studio head --capture DIR [--mesh M] [--template] --out head.ply [--truth M]";
inline constexpr const char* kHeadSummary =
    "a scalp-labelled head for a capture: a mesh aligned to it, or the template fitted to it";

}  // namespace ss::cli
