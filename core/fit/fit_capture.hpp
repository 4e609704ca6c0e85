#pragma once
// A capture folder (docs/capture-folder.md) read for a strand fit: every view's pinhole camera,
// hair (and body) mask, orientation and variance, computing the orientation map from the photo
// where the folder has none; the head mesh with its scalp labels; the ground truth's path.
#include "core/fit/capture_head.hpp"
#include "core/fit/fit_problem.hpp"
#include "core/scene/mesh.hpp"

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ss::fit {

struct FitCaptureOptions {
  // A mesh of the head to use instead of the folder's head.obj (capture units and axes are not
  // applied: metres, y up): with labels as it is, without aligned and labelled; empty = the
  // folder's head.obj, else one built from the masks.
  std::filesystem::path head_mesh;
  // A head mesh already in memory (a scene node), metres and y up; wins over head_mesh.
  std::shared_ptr<const MeshData> head_data;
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

// Reads the folder. The head: a labelled mesh (options.head_mesh, or the folder's head.obj when
// it has labels) as it is; an unlabelled one aligned to the capture's visual hull and its scalp
// labelled from the hair masks; none: the template bust fitted to the capture
// (core/fit/capture_head.hpp); notes say which. Throws
// std::runtime_error (FileError for file problems) naming the file: no cameras or images, a view
// without hair mask, a plane or photo whose size differs from its camera, unreadable or
// out-of-range planes (non-finite variance), a labelled head with an empty scalp, a head that
// cannot be found or aligned (no body masks, residual too large); and,
// with compute_missing_maps off, a view without orientation map. `progress` gets the fraction
// done and returns false to cancel (std::runtime_error "cancelled").
FitCapture load_fit_capture(const std::filesystem::path& dir, const FitCaptureOptions& options = {},
                            const std::function<bool(double)>& progress = {});

// Which head find_capture_head starts from.
struct CaptureHeadRequest {
  std::filesystem::path mesh_file;       // a head mesh file, metres and y up
  std::shared_ptr<const MeshData> mesh;  // or a mesh in memory (a scene node); wins over the file
  bool use_template = false;             // neither: ignore the folder's head.obj too
};

// The head of the capture in `dir` for the fit, written by `strand-studio head` and the Fit
// workspace's Find head: the requested mesh, else the folder's head.obj (capture units and axes
// applied), aligned to the capture and its scalp labelled; neither (or use_template): the
// template bust fitted to the capture (see head_for_capture). Throws FileError naming the folder
// or the mesh as head_for_capture and scan_capture_folder describe; JobCancelled when
// `progress` (may be null) is cancelled.
CaptureHead find_capture_head(const std::filesystem::path& dir,
                              const CaptureHeadRequest& request = {},
                              JobProgress* progress = nullptr);

}  // namespace ss::fit
