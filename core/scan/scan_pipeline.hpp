#pragma once
// The whole scan of seed 002: a time-of-flight capture of a person turning in front of one depth
// camera to one watertight, labelled mesh of body and hairstyle. Stages, in order:
//   average   temporal average mesh per view (§4) and its hair region;
//   register  rigid registration of the views on their non-hair surface, pairwise ICP and a
//             global multi-view refinement; views that cannot be registered are left out;
//   refine    the energy of eq. 1-6 (Laplacian detail, correspondence midpoints, edge springs)
//             alternated with ICP, α/β moving from (0.01, 1) to (1, 0), until the energy stops
//             decreasing;
//   poisson   Poisson reconstruction of the refined views' oriented points (a helper process);
//   labels    hair / body labels carried onto the final mesh;
// and, when the capture holds the simulator's truth, the error to the true surface of this
// result and of a naive baseline (average meshes + rigid registration + Poisson only).
#include "core/scan/tof_capture.hpp"
#include "core/scan/view_mesh.hpp"
#include "core/scene/mesh.hpp"

#include <Eigen/Geometry>

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ss::scan {

struct ScanOptions {
  int max_refine_iterations = 7;  // outer iterations of the energy / ICP alternation
  // α, β move from the seed's (0.01, 1) to its final (1, 0) over this many iterations and stay
  // there for the rest (detail_energy_schedule).
  int ramp_iterations = 4;
  double min_relative_decrease = 0.01;   // stop when the energy falls by less than this share
  int poisson_depth = 8;                 // octree depth of the Poisson reconstruction
  std::filesystem::path poisson_helper;  // the strand-studio-poisson executable
  bool baseline = true;                  // also reconstruct the naive baseline (with truth)
  float turn_step_rad = 0.785398f;       // expected turn of the person between views
};

// What a scan measured. Distances in centimetres, times in seconds.
struct ScanReport {
  double eps_before_cm = 0;                  // ε after rigid registration, before refinement
  double eps_after_cm = 0;                   // ε after the last refinement iteration
  std::vector<double> eps_per_iteration_cm;  // ε after each refinement iteration
  std::vector<double> energy_per_iteration;  // eq. 1 after each refinement iteration
  std::vector<int> excluded_views;           // views left out (not registered)
  std::vector<std::string> warnings;
  // Against the simulator's truth (present when the capture has it): distances from the
  // result's surface to the true surface, over all of it and where the truth is hair.
  std::optional<double> gt_mean_cm, gt_p95_cm, gt_hair_mean_cm, gt_hair_p95_cm;
  std::optional<double> naive_gt_mean_cm, naive_gt_p95_cm, naive_gt_hair_mean_cm,
      naive_gt_hair_p95_cm;
  // From the capture in memory to the final mesh: average, register, refine and poisson. The
  // evaluation against the truth and the baseline come after and are timed only per stage.
  double seconds_total = 0;
  std::vector<std::pair<std::string, double>> seconds_per_stage;  // in stage order
};

struct ScanResult {
  std::vector<ViewMesh> views;                   // average meshes, each in its camera frame
  std::vector<ViewMesh> refined;                 // the same meshes after refinement
  std::vector<Eigen::Isometry3d> initial_poses;  // camera_to_common after rigid registration
  std::vector<Eigen::Isometry3d> final_poses;    // camera_to_common after refinement
  std::vector<std::uint8_t> registered;          // per view, 0 when left out
  // The final watertight mesh, labels Hair / Body, in the scan's output frame: metres, y up,
  // the person facing +z, centred on the mesh's bounding box in x and z, feet-side down.
  MeshData mesh;
  // Maps the common frame (view 0's camera: x right, y down, z forward) to the output frame.
  Eigen::Isometry3d common_to_output = Eigen::Isometry3d::Identity();
  ScanReport report;
};

// Progress and cancel for a scan run as a job: stage names as in the header comment.
struct ScanProgress {
  std::function<void(const std::string& stage, double fraction)> on_progress;
  // Called after every refinement iteration with ε (cm) so far, for live plots.
  std::function<void(const std::vector<double>& eps_cm)> on_iteration;
  const std::atomic<bool>* cancel = nullptr;  // set to stop; run_scan then throws ScanCancelled
};

struct ScanCancelled : std::runtime_error {
  ScanCancelled() : std::runtime_error("scan cancelled") {}
};

// Runs every stage on `capture`. Throws std::invalid_argument naming the view for views without
// foreground or of inconsistent sizes, std::runtime_error when fewer than two views register or
// the Poisson helper fails, and ScanCancelled when cancelled.
ScanResult run_scan(const TofCapture& capture, const ScanOptions& options = {},
                    const ScanProgress* progress = nullptr);

}  // namespace ss::scan
