#pragma once
// Fit inputs rendered from known strands, without photographs: per camera the hair and body
// masks and, as the orientation map, the projected direction of the visible strands
// (synthetic::render_strand_directions), with a uniform variance. For tests and benchmarks of
// the fit, where computing Gabor maps from renders would only add time.
#include "core/fit/fit_problem.hpp"
#include "core/scene/camera_rig.hpp"
#include "core/scene/mesh.hpp"
#include "core/scene/strand_set.hpp"
#include "core/synthetic/hairstyle.hpp"

#include <cstdint>
#include <vector>

namespace ss::fit {

// One FitViewInput per camera of `rig` (at the camera's size): angle = the rendered direction
// (NaN where no strand is seen), variance = `variance` everywhere (rad^2), hair mask where hair
// is the front surface, body mask where the head covers the pixel. Throws std::invalid_argument
// as render_strand_directions does.
std::vector<FitViewInput> render_fit_views(const CameraRigData& rig, const MeshData& head,
                                           const StrandSetData& strands, float variance = 0.05f);

struct SyntheticFitSceneOptions {
  synthetic::HairPreset style = synthetic::HairPreset::Straight;
  std::uint64_t seed = 1;
  std::size_t strands = 200;  // of the truth
  int views = 6;
  int size = 96;             // square images, pixels
  int head_resolution = 32;  // make_head_bust's marching resolution
};

// The demo's head (labelled) and hairstyle, cameras as synth-capture places them, and the views
// rendered from the truth: a small fit problem whose answer is known.
struct SyntheticFitScene {
  MeshData head;
  StrandSetData truth;
  CameraRigData rig;
  std::vector<FitViewInput> views;
};
SyntheticFitScene make_synthetic_fit_scene(const SyntheticFitSceneOptions& options = {});

}  // namespace ss::fit
