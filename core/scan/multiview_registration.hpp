#pragma once
// Initial rigid registration of the views of a turning person (seed 002 §7): pairwise ICP on the
// non-hair surface from a turntable guess, then a global multi-view refinement with loop closure.
#include "core/scan/correspondence.hpp"
#include "core/scan/icp.hpp"
#include "core/scan/view_mesh.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace ss::scan {

struct MultiviewOptions {
  // The person turns by about turn_step (radians) about the camera's y axis (down) between
  // consecutive views. turn_sign +1 or -1 fixes the direction (+1: seen in the camera frame the
  // body rotates by +turn_step about +y, right-handed, so its front turns from -z towards -x);
  // 0 tries both on the first pair that registers (the fit with the larger overlap wins unless its
  // rms is 1.5 times the other's) and keeps that direction from then on. An imposed wrong sign
  // can register views wrongly at low rms on smooth bodies; leave it at 0 unless known.
  double turn_step = M_PI / 4;
  int turn_sign = 0;
  // The turning axis runs through the centroid of a view's non-hair points pushed back along z
  // by this typical body radius, metres.
  double body_radius = 0.12;
  IcpOptions icp = default_icp();
  double max_rms = 0.01;  // metres; a pair above this does not register its view
  // Radians; a pair whose ICP rotation strays farther from the turntable guess does not register
  // its view (guards against front-onto-back fits across a skipped view).
  double max_turn_error = 0.5;
  int min_pairs = 200;  // correspondences a pair needs to register or to join the global step
  int global_iterations = 10;
  // View pairs are linked in the global step when they are at most this many registered views
  // apart around the loop (1: neighbours and the loop closure).
  int global_neighbours = 2;
  static IcpOptions default_icp() {
    IcpOptions o;
    o.correspondence.max_distance = 0.08f;
    o.correspondence.skip_hair_source = true;
    o.correspondence.skip_hair_target = true;
    return o;
  }
};

struct PairRegistration {
  int source = 0, target = 0;  // view indices; source registered onto target
  double rms = 0;              // metres, point-to-plane, at the final poses
  int pairs = 0;
};

struct UnregisteredView {
  int view = 0;
  std::string reason;
};

struct MultiviewResult {
  // Per view, its camera frame to the common frame (view 0's camera frame); identity for views
  // that could not be registered (listed in `unregistered`, never to be merged).
  std::vector<Eigen::Isometry3d> camera_to_common;
  std::vector<std::uint8_t> registered;    // per view 1 when camera_to_common is valid
  std::vector<PairRegistration> pairwise;  // each chain step k -> its anchor, after ICP
  std::vector<PairRegistration> global;    // every pair linked in the global step, at the end
  std::vector<UnregisteredView> unregistered;
  int global_iterations = 0;
};

// Registers meshes[1..r-1] to meshes[0] (fixed). View k is first posed from the previous
// registered view j of its chain by a turn of (k - j) * turn_step about the estimated body axis
// and refined by ICP on non-hair vertices. When r * turn_step is a full turn there are two
// chains from view 0: forwards 1..r/2 and backwards r-1..r/2+1 (view r-1 onto view 0 by
// -turn_step), otherwise one forward chain. A view whose ICP leaves fewer than min_pairs pairs,
// rms above max_rms or a rotation more than max_turn_error from the guess is reported and left
// out, and its chain continues from its predecessor. Then, with view 0 fixed, all registered
// views are refined jointly: correspondences over every linked pair including the loop closure,
// one linearised Huber-weighted point-to-plane least squares in all the poses, repeated up to
// global_iterations times. Throws std::invalid_argument for no views, or view 0 with fewer than
// min_pairs non-hair vertices.
MultiviewResult register_views(const std::vector<ViewMesh>& meshes,
                               const MultiviewOptions& options = {});

struct EpsilonOptions {
  CorrespondenceOptions correspondence{};
  int min_pairs = 100;  // a view pair counts as overlapping from this many correspondences
};

// The seed's epsilon: the mean distance (metres) between corresponding vertices of different
// views, over the correspondences (find_correspondences, source i onto target j for every
// ordered pair i != j) of all overlapping pairs, with the meshes placed by camera_to_common.
// Returns 0 when no pair overlaps. Throws std::invalid_argument when the sizes differ.
double correspondence_epsilon(const std::vector<ViewMesh>& meshes,
                              const std::vector<Eigen::Isometry3d>& camera_to_common,
                              const EpsilonOptions& options = {});

}  // namespace ss::scan
