#pragma once
// `strand-studio simulate (--project P | --demo STYLE) --track PRESET|FILE --frames N --out DIR
// [--report FILE.json] [--driver simulate|learned|rigid] [--model FILE]`: animates a hairstyle
// under a head motion (guides simulated, or driven by a learned inertial model, or carried
// rigidly; every strand following its nearest guides) and bakes one strand file per frame.
#include "app/cli/subcommand.hpp"
#include "core/dynamics/animation_source.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ss::cli {

// A hairstyle to animate and where it came from (shared by simulate and train-dynamics).
struct NamedSource {
  std::string name;  // "demo wavy", "hair.ssproj (strand set 'Hair')"
  dynamics::AnimationSource source;
  // The scene the source came from (the demo's head, hair, guides and cameras, or the project's),
  // for writing the head mesh with the animation.
  std::shared_ptr<const Scene> scene;
};
// The demo hairstyle `style` (straight, wavy, curly; UsageError otherwise) with the analytic bust
// as collider.
NamedSource demo_animation_source(const std::string& style, std::uint64_t seed);
// The --project P / --demo STYLE choice of simulate and train-dynamics: exactly one given, and a
// demo style that exists; UsageError otherwise.
void check_animation_source_args(const std::optional<std::string>& project,
                                 const std::optional<std::string>& demo);
// The strand set a project animates (dynamics::animation_source: the visible one with the most
// strands, node transforms applied), its first closed mesh (a labelled scalp first) as collider,
// and its first pose track; prints the notes about meshes that cannot collide. Throws on a bad
// project or one without strands.
NamedSource project_animation_source(const std::filesystem::path& path);

// The declaration of simulate for the subcommand table, and its options.
const Subcommand& simulate_subcommand();
const std::vector<OptionSpec>& simulate_options();
inline constexpr const char* kSimulateUsage =
    "strand-studio simulate (--project P | --demo STYLE) --track PRESET|FILE --frames N "
    "--out DIR|FILE.glb|FILE.usda [--format EXT] [--preset NAME] [--report FILE.json] [--driver "
    "simulate|learned|rigid] [--model FILE]";
inline constexpr const char* kSimulateSummary =
    "bake hair dynamics under a head motion (nod, shake, turn, walk, or a JSON/CSV/glTF track) "
    "to one strand file per frame or one animation file (.glb, .usda)";

// Runs simulate on its words (without the program and subcommand names). The hairstyle is the
// demo's (10,000 strands; the analytic bust is the collider) or the first strand set of a
// project (its first closed mesh, a labelled scalp preferred, is the collider; without one the
// hair collides with nothing, which is said). The track is a preset (--fps, --amplitude,
// --frequency, --pivot), a pose track file (.json, .csv, .gltf, .glb) or "project" (the
// project's first pose track); a track shorter than --frames holds its last pose. The guides are
// simulated (--driver simulate, the default), moved by a learned inertial model (--driver
// learned --model FILE, a file of train-dynamics) or carried rigidly (--driver rigid). Writes
// DIR/frame_0000.hair ... (--format), or with --out FILE.glb / FILE.usda the whole sequence to
// one file: the scene's meshes with the head motion and the hair's frames (--preset records or
// applies a tool's units and axes). Frames are written on a writer thread while the next ones
// are simulated (at most a few frames wait in memory). With --report, a JSON report: ms_per_frame
// (mean wall time of a frame, the settled first frame excluded), ms_per_frame_by_stage
// (root_transform, guide_sim, collisions, follow), write_ms_per_frame (the writer thread's time per
// frame), writer_wait_ms_per_frame (the simulation thread's time on the writer's behalf: copying
// frames to it, waiting for a free slot and for the last frames), bake_ms (simulation and writing,
// wall), max_segment_length_error (relative), max_penetration_m (deepest point inside the collider
// over all frames, roots excluded) and more. Returns 0 on success, 1 when reading, simulating or
// writing fails (a one-line error naming the file on stderr) and 2 on usage errors.
int run_simulate(const std::vector<std::string>& args);

}  // namespace ss::cli
