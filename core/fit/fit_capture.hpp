#pragma once
// A capture folder (docs/capture-folder.md) read for a strand fit: every view's pinhole camera,
// hair (and body) mask, orientation and variance, computing the orientation map from the photo
// where the folder has none; the head mesh with its scalp labels; the ground truth's path.
#include "core/fit/fit_problem.hpp"
#include "core/scene/mesh.hpp"

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ss::fit {

struct FitCaptureOptions {
  // A labelled mesh (PLY with a per-vertex label) of the head to use instead of the folder's
  // head.obj; empty = the folder's.
  std::filesystem::path head_mesh;
  bool compute_missing_maps = true;  // else a view without orientation map is an error
  int threads = 0;                   // orientation maps; 0 = all cores
};

struct FitCapture {
  std::vector<FitViewInput> views;
  std::shared_ptr<const MeshData> head;  // metres, y up, with region labels
  std::filesystem::path ground_truth;    // strands.hair, or empty
  double scale = 1.0;                    // the capture's units to metres (capture.json)
  char up = 'y';                         // the capture's up axis
  std::vector<std::string> notes;        // what was computed or assumed, one line each
};

// Reads the folder. A synthetic capture's head.obj (no labels in OBJ) takes its labels from the
// procedural head that capture.json's seed names, when it matches vertex for vertex. Throws
// std::runtime_error (FileError for file problems) naming the file: no cameras or images, a view
// without hair mask, a plane or photo whose size differs from its camera, unreadable or
// out-of-range planes (non-finite variance), no head mesh, a head without scalp labels; and,
// with compute_missing_maps off, a view without orientation map. `progress` gets the fraction
// done and returns false to cancel (std::runtime_error "cancelled").
FitCapture load_fit_capture(const std::filesystem::path& dir, const FitCaptureOptions& options = {},
                            const std::function<bool(double)>& progress = {});

}  // namespace ss::fit
