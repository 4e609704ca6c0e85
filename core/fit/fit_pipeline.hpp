#pragma once
// The strand fit of a capture folder as one job, set up one way for the `fit` command and the
// studio's Fit workspace: read the folder (maps computed where missing), build the problem (head,
// optional hair mesh), initialise the strands and read the ground truth in the capture's frame.
// The defaults below are the fit's defaults everywhere (docs/fit.md).
#include "core/fit/fit_capture.hpp"
#include "core/fit/fit_init.hpp"
#include "core/fit/fit_problem.hpp"
#include "core/fit/fit_solver.hpp"
#include "core/fit/strand_param.hpp"
#include "core/scene/strand_set.hpp"

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ss::fit {

enum class InitMethod { Groom, Grow };
const char* init_method_name(InitMethod method);  // "groom", "grow"
bool parse_init_method(const std::string& name, InitMethod* method);

// Solver options of a capture fit: 400 iterations, every view in every iteration, strands in the
// progress every 10 iterations; weights and learning rate as FitOptions has them.
FitOptions default_capture_fit_options();

struct FitJobOptions {
  std::filesystem::path capture;  // the capture folder (docs/capture-folder.md)
  // A head mesh, metres and y up: labelled, used as it is; unlabelled, aligned to the capture
  // and its scalp labelled from the masks. Empty: the folder's head.obj in the capture's units
  // and axes (aligned and labelled), else the template bust fitted to the capture.
  // `head_mesh_data` (a mesh already in memory, such as a scene node) wins over `head_mesh`.
  std::filesystem::path head_mesh;
  std::shared_ptr<const MeshData> head_mesh_data;
  // The hair surface instead of the masks' visual hull: a scan or imported mesh, metres and y up.
  // `hair_mesh_data` (a mesh already in memory, such as a scene node) wins over `hair_mesh`.
  std::filesystem::path hair_mesh;
  std::shared_ptr<const MeshData> hair_mesh_data;
  // Ground-truth strands for P/R/F. Empty: the capture's own strands.hair when it has one. The
  // capture's own file is read in the capture's units and up axis; any other file as
  // read_strands guesses.
  std::filesystem::path ground_truth;
  bool score = true;  // false: no ground truth is read
  InitMethod init = InitMethod::Groom;
  InitOptions init_options;  // 10,000 strands of 100 points, 25 cm, seed 1
  FitOptions solver = default_capture_fit_options();
  int threads = 0;  // orientation maps computed while reading; 0 = all cores
};

// Everything a fit runs on, and what was noted while preparing it.
struct FitSetup {
  std::shared_ptr<const MeshData> head;  // metres, y up, with region labels
  FitProblem problem;
  StrandParam initial;
  std::optional<StrandSetData> truth;  // metres, y up (the fit's frame); none without one
  std::filesystem::path truth_path;
  std::string surface;             // "visual hull" or the hair mesh's name
  std::vector<std::string> notes;  // one line each: maps computed, labels taken, units guessed
};

// Prepares the fit of `options.capture`. `progress` gets the fraction of the preparation done and
// returns false to cancel (std::runtime_error "cancelled"). Throws std::runtime_error (FileError
// for files) naming the file for an unusable capture, head, hair mesh or ground truth (including
// a ground truth without strands), before any solver work on the ground truth's account.
FitSetup prepare_fit(const FitJobOptions& options,
                     const std::function<bool(double)>& progress = {});

}  // namespace ss::fit
