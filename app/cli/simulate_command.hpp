#pragma once
// `strand-studio simulate (--project P | --demo STYLE) --track PRESET|FILE --frames N --out DIR
// [--report FILE.json]`: animates a hairstyle under a head motion (guides simulated, every
// strand following its nearest guides) and bakes one strand file per frame.
#include "app/cli/args.hpp"

#include <string>
#include <vector>

namespace ss::cli {

// The options of simulate (for help text and for the subcommand table).
const std::vector<OptionSpec>& simulate_options();
inline constexpr const char* kSimulateUsage =
    "strand-studio simulate (--project P | --demo STYLE) --track PRESET|FILE --frames N --out DIR "
    "[--report FILE.json]";
inline constexpr const char* kSimulateSummary =
    "bake hair dynamics under a head motion (nod, shake, turn, walk, or a JSON/CSV/glTF track) "
    "to one strand file per frame";

// Runs simulate on its words (without the program and subcommand names). The hairstyle is the
// demo's (10,000 strands; the analytic bust is the collider) or the first strand set of a
// project (its first closed mesh, a labelled scalp preferred, is the collider; without one the
// hair collides with nothing, which is said). The track is a preset (--fps, --amplitude,
// --frequency, --pivot), a pose track file (.json, .csv, .gltf, .glb) or "project" (the
// project's first pose track); a track shorter than --frames holds its last pose. Writes
// DIR/frame_0000.hair ... and, with --report, a JSON report: ms_per_frame (mean wall time of a
// frame, the settled first frame excluded), ms_per_frame_by_stage (root_transform, guide_sim,
// collisions, follow), max_segment_length_error (relative), max_penetration_m (deepest point
// inside the collider over all frames, roots excluded) and more. Returns 0 on success, 1 when
// reading, simulating or writing fails (a one-line error naming the file on stderr) and 2 on
// usage errors.
int run_simulate(const std::vector<std::string>& args);

}  // namespace ss::cli
