#pragma once
// One step of the global refinement of seed 002 §6-§7: with the rigid poses fixed, move the
// vertices of all view meshes at once to lower
//   E = E_localfeature + α E_dist + β E_spring                                    (eq. 1)
// where E_localfeature keeps every vertex's uniform Laplacian coordinate δ_l (eq. 2) up to a local
// similarity T_l (eq. 3, 4), E_dist pulls corresponded vertices to the midpoints of their pairs
// (eq. 5) and E_spring is the sum of squared edge lengths (eq. 6). The views' blocks sit on the
// diagonal of one sparse system (the seed's ref. [22]); since E_dist uses midpoints held fixed
// during the step, the blocks do not couple and each view stays in its own camera frame.
//
// T_l depends on the new positions. Kept symbolic (Sorkine et al. 2004) it couples x, y and z
// into a 3n x 3n system whose factorisation takes 18 s for 25k vertices here; instead T_l is
// fitted to the last solution (eq. 4, exact rotation and scale) and the solve repeated, as in
// dual Laplacian editing (Au et al. 2006). The matrix then is the same for x, y and z and for
// every repetition: factorised once per step, three right-hand sides per solve.
#include "core/scan/correspondence.hpp"
#include "core/scan/view_mesh.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <vector>

namespace ss::scan {

// Pairs found with view `source_view` as source and `target_view` as target, e.g. by
// find_correspondences. Give both directions: eq. 5 moves only the source vertex of a pair.
struct ViewCorrespondences {
  int source_view = 0;
  int target_view = 0;
  std::vector<Correspondence> pairs;
};

enum class SpringRest : std::uint8_t {
  // Eq. 6 as the seed writes it: sum of |v_l - v_m|^2, springs of rest length zero. A membrane
  // energy: at the seed's first weights (0.01, 1) it contracts each mesh towards the points
  // E_dist holds (eight overlapping 64 x 50 views shrink to 62 % of their size in one step),
  // and the rigid ICP that follows cannot undo a contraction.
  Zero,
  // Sum of |(v_l - v_m) - (v0_l - v0_m)|^2 over the average mesh's edges v0: the same matrix,
  // springs that resist change rather than length, so they smooth the motion and never shrink.
  Initial,
};

struct DetailEnergyOptions {
  int local_iterations = 4;     // solves per step, each with T_l re-fitted to the last one (>= 1)
  double anchor_weight = 1e-8;  // pull of every vertex to its position at the step's start;
                                // removes the null space (translations) without visible effect
  double tolerance = 1e-6;      // metres: stop repeating once no vertex moved by more
  SpringRest spring_rest = SpringRest::Initial;  // see SpringRest
};

// Energy terms summed over all views, in m^2.
struct DetailEnergyTerms {
  double local_feature = 0;  // eq. 3 with T_l from eq. 4
  double dist = 0;           // eq. 5, midpoints from the positions at the step's start
  double spring = 0;         // eq. 6 or its Initial variant, as the options say
  double total = 0;          // local_feature + alpha * dist + beta * spring
};

struct DetailEnergyResult {
  std::vector<std::vector<Eigen::Vector3f>> points;  // per view, its camera frame, metres
  DetailEnergyTerms before, after;                   // at the step's start and its result
  double mean_distance_before = 0;                   // ε (seed §8) over the given pairs, metres
  double mean_distance_after = 0;                    // the same pairs at the new positions
  int solves = 0;                                    // linear solves (three right-hand sides each)
  bool refactored = false;                           // the matrix was factorised anew for this step
};

// The refinement energy over fixed meshes. Their connectivity, Laplacian coordinates and the
// system's sparsity pattern are built and analysed once here; a step refactorises only when α,
// β or the number of correspondences of some vertex differ from the previous step's.
class DetailEnergySolver {
 public:
  // `views` are the average meshes whose details are preserved (points in each camera frame,
  // triangles). Throws std::invalid_argument naming the view and vertex for no views,
  // non-finite points, triangle indices out of range or repeated within a triangle.
  explicit DetailEnergySolver(const std::vector<ViewMesh>& views,
                              const DetailEnergyOptions& options = {});
  ~DetailEnergySolver();
  DetailEnergySolver(const DetailEnergySolver&) = delete;
  DetailEnergySolver& operator=(const DetailEnergySolver&) = delete;

  // One step from the meshes' own points.
  DetailEnergyResult solve(const std::vector<Eigen::Isometry3d>& camera_to_common,
                           const std::vector<ViewCorrespondences>& correspondences, double alpha,
                           double beta);
  // One step from `current` points (per view, camera frame; e.g. the previous step's result);
  // details are still those of the meshes given at construction. Throws std::invalid_argument
  // for a pose count or point count that does not match the views, non-finite or non-rigid
  // poses, non-finite points, correspondences naming views or vertices out of range or a view
  // with itself, and α, β negative or not finite; std::runtime_error if the factorisation fails.
  DetailEnergyResult solve(const std::vector<std::vector<Eigen::Vector3f>>& current,
                           const std::vector<Eigen::Isometry3d>& camera_to_common,
                           const std::vector<ViewCorrespondences>& correspondences, double alpha,
                           double beta);

  std::size_t view_count() const;
  std::size_t vertex_count() const;  // over all views

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct DetailWeights {
  double alpha = 0.01;
  double beta = 1;
};

// α and β for refinement iteration k of n (k = 0 .. n-1), from the seed's (0.01, 1) at k = 0 to
// (1, 0) at k = n-1. With t = k / (n-1): α = 0.01^(1-t), geometric so that each step multiplies
// it by the same factor across its two decades, and β = 1 - t, linear. n = 1 gives (0.01, 1).
// Throws std::invalid_argument for n < 1 or k outside 0..n-1.
DetailWeights detail_energy_schedule(int k, int n);

// ε of seed §8: the mean distance in the common frame between the two vertices of all given
// pairs, in metres; 0 without pairs. Same argument checks as DetailEnergySolver::solve.
double mean_correspondence_distance(const std::vector<std::vector<Eigen::Vector3f>>& points,
                                    const std::vector<Eigen::Isometry3d>& camera_to_common,
                                    const std::vector<ViewCorrespondences>& correspondences);

}  // namespace ss::scan
