#pragma once
// A simulated time-of-flight scan (seed 002 §4): the demo bust with its hair surface turning in
// front of a fixed SR4000-like depth camera, each view a burst of noisy depth + amplitude frames.
//
// World: metres, right-handed, y up, the face looks towards +z, the cranium centre at the origin.
// The camera stands camera_distance in front of the turning axis (on +z) at camera_height, level,
// looking towards -z (camera x = world x, camera y = -world y, camera z = -world z). Between views
// the person turns by turn_step about the vertical axis through the body's centre (positive =
// counter-clockwise seen from above), so view k sees the person rotated by k * turn_step.
//
// What the frames contain, and why:
// - depth noise: Gaussian along the viewing ray, sigma = depth_noise * (d / reference_distance)^2
//   * sqrt(reference_amplitude / amplitude), the usual TOF behaviour (shot noise on a weaker
//   return), with reference_amplitude the return of frontal skin at reference_distance;
// - a per-pixel systematic bias along the ray, fixed over a view's frames: a smooth field of
//   body_bias_max at most on skin, and hair_bias_min..hair_bias_max inside hair (returns mixed
//   from inside the hair volume, seed Fig. 3c), limited by the hair's thickness along the ray;
//   the field differs per view, so one hair point seen from two views lands at two depths;
// - extra per-frame noise hair_temporal_noise on hair returns, which is how a pipeline finds hair
//   (temporal depth variance), besides their lower amplitude (hair_reflectivity < skin);
// - flying pixels: each pixel integrates supersampling^2 rays; returns are summed as phasors of
//   the modulation frequency (unambiguous range modulation_range), so a pixel straddling a depth
//   edge reports an in-between depth and a lower amplitude, as real sensors do;
// - amplitude: reflectivity * cos(incidence) / d^2 (d in metres), plus noise, clamped to [0, 1];
//   below min_amplitude the camera reports no return (depth 0);
// - a wall at background_distance (camera z) behind the person, or no return when it is 0;
// - per-frame rigid sway of the person (frame 0 is exactly the view's true pose), applied to the
//   once-cast surface per pixel through its tangent plane;
// - per view, a turn of the head and hair against the torso (up to head_turn about a random axis
//   through the joint of skull and spine, faded out down the neck), then a low-frequency
//   non-rigid deformation of the body (sum of three sinusoids of the world position,
//   |displacement| <= deformation), both applied to the meshes before casting.
#include "core/scan/tof_capture.hpp"
#include "core/synthetic/hairstyle.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace ss::scan {

struct TofSimOptions {
  std::uint64_t seed = 1;  // head shape, hairstyle, deformation, noise
  int views = 8;
  int frames = 100;  // per view
  synthetic::HairPreset style = synthetic::HairPreset::Straight;
  std::size_t strands = 0;  // strands of the hairstyle, 0 = the preset's default

  // Camera and turning.
  double camera_distance = 1.3;       // optical centre to the turning axis, metres
  double camera_height = -0.15;       // world y of the optical axis, metres (mid-bust)
  double turn_step = 0.785398163397;  // radians between views (45°)
  int width = 176, height = 144;      // pixels
  double hfov = 0.760964;             // horizontal field of view, radians (43.6°)
  double vfov = 0.603884;             // vertical field of view, radians (34.6°)
  int supersampling = 3;              // rays per pixel along each axis

  // Noise and bias, metres.
  float depth_noise = 0.004f;       // sigma at reference_distance on frontal skin
  float reference_distance = 1.3f;  // metres
  // Systematic bias on skin, 0..this, farther, from a smooth field over each view's pixels: the
  // sensor's error depends on reflectance, incidence and distance, so it differs between views
  // (SR4000: ±1 cm absolute accuracy specified). It is what makes the seed's views disagree by
  // 1.1-4.5 cm before its refinement; much less and the views agree to within the grid's
  // sampling before any refinement.
  float body_bias_max = 0.012f;
  float hair_bias_min = 0.005f;  // systematic bias inside hair, farther
  float hair_bias_max = 0.03f;
  float hair_temporal_noise = 0.012f;  // extra per-frame sigma of hair returns
  float amplitude_noise = 0.01f;       // sigma of the amplitude, absolute
  float min_amplitude = 0.004f;        // weaker returns give no depth
  double modulation_range = 5.0;       // unambiguous range (SR4000 at 30 MHz), metres

  // Materials (reflectivity in [0, 1]).
  float skin_reflectivity = 0.9f;
  float hair_reflectivity = 0.3f;
  float wall_reflectivity = 0.8f;
  float background_distance = 3.0f;  // wall depth along the optical axis; 0 = nothing behind

  // Motion.
  float jitter_translation = 0.0003f;  // sigma per axis of the per-frame sway, metres
  float jitter_rotation = 0.0008f;     // sigma of the per-frame sway angle, radians (~0.05°)
  float deformation = 0.008f;          // largest displacement of the per-view deformation, metres
  float head_turn = 0.0f;              // largest turn of the head against the torso per view, rad
};

// Per view, what each pixel saw in the simulation (row-major, width x height).
struct TofPixelTruth {
  // RegionLabel of the surface most of the pixel's returned signal came from (Hair, Scalp, Face,
  // Body), Unlabelled for the wall or no return.
  std::vector<std::uint8_t> label;
  // The view's systematic bias added along the ray, metres (amplitude-weighted over the pixel's
  // returns from the person; 0 off the person).
  std::vector<float> bias_m;
  // Share of the pixel's returned signal that came from the wall (0 on the person, 1 on the
  // wall); pixels strictly between are mixed depth-edge pixels.
  std::vector<float> background_share;
};

// What the camera looks at: the demo bust (HeadParams{seed}) and the closed outer surface of its
// hair and head (build_hair_volume of the preset's hairstyle with that seed), world coordinates.
struct TofScene {
  MeshData head;                            // closed bust, labels Scalp, Face, Body
  std::shared_ptr<const MeshData> surface;  // closed, labels Hair where the hair forms it
};

// Builds the scene of options.seed, options.style and options.strands (about half a second for
// the default 10k strands). Deterministic for any thread count.
TofScene make_tof_scene(const TofSimOptions& options);

// Simulates options.views views of options.frames frames of make_tof_scene(options). The truth
// holds the undeformed world surface (hair volume outer surface with labels) and each view's
// world-to-camera pose at its first frame. When pixel_truth is given it receives one
// TofPixelTruth per view. Deterministic for (options) and any thread count. Throws
// std::invalid_argument for bad options (counts out of range, non-finite or non-positive
// distances, fields of view outside (0, pi), etc.).
TofCapture simulate_tof_capture(const TofSimOptions& options,
                                std::vector<TofPixelTruth>* pixel_truth = nullptr);
// The same on a scene built earlier (to simulate one scene under several settings); the
// options' seed still drives deformation and noise, their style and strands are not used.
// Throws std::invalid_argument also for a scene without faces.
TofCapture simulate_tof_capture(const TofScene& scene, const TofSimOptions& options,
                                std::vector<TofPixelTruth>* pixel_truth = nullptr);

// The SR4000-like intrinsics of the options: fx = (width / 2) / tan(hfov / 2), likewise fy, and
// the principal point at the image centre (cx = width / 2, measured from the top-left corner).
TofIntrinsics tof_intrinsics(const TofSimOptions& options);

}  // namespace ss::scan
