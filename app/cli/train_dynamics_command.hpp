#pragma once
// `strand-studio train-dynamics (--project P | --demo STYLE) --out MODEL [--report FILE.json]`:
// trains the learned inertial model (HADES eq. 6, core/dynamics/inertial_training) on sequences
// recorded from the guide simulator and writes its weights for `simulate --driver learned`.
#include "app/cli/subcommand.hpp"

#include <string>
#include <vector>

namespace ss::cli {

// The declaration of train-dynamics for the subcommand table, and its options.
const Subcommand& train_dynamics_subcommand();
const std::vector<OptionSpec>& train_dynamics_options();
inline constexpr const char* kTrainDynamicsUsage =
    "strand-studio train-dynamics (--project P | --demo STYLE) --out MODEL [--report FILE.json]";
inline constexpr const char* kTrainDynamicsSummary =
    "train the learned inertial hair model on simulated head motions and report its held-out "
    "error against the simulator and rigid hair";

// Runs train-dynamics on its words (without the program and subcommand names). The hairstyle
// comes as in simulate (--demo or --project); its guides (--guides, default 1000) are those
// simulate would use. Training data: the simulator under motion presets with amplitude and
// frequency drawn around their defaults (--tracks per preset, --frames, --fps, --seed), held-out
// motion from another draw; or the track files of --track-files (comma separated, the last one
// held out). Prints and (with --report) writes: held-out mean/RMS/max point error of the learned
// model and of rigid hair against the simulator (metres), ms per frame of the learned driver and
// of the simulator on all guides, the training loss and time. Returns 0 on success, 1 when
// reading, training or writing fails (a one-line error naming the file on stderr) and 2 on usage
// errors.
int run_train_dynamics(const std::vector<std::string>& args);

}  // namespace ss::cli
