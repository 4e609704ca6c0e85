#pragma once
// How far an orientation map is from known image directions (for example the projected
// ground-truth strands of a synthetic capture), per pixel and on average. Angles follow the
// orientation-map convention: theta in radians, the strand running along (sin theta, cos theta)
// in pixel coordinates with x right and y down (0 vertical, pi/2 horizontal), modulo pi.
#include "core/scene/camera_rig.hpp"
#include "core/scene/mesh.hpp"
#include "core/scene/strand_set.hpp"

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace ss {

// The pi-periodic distance between two directions: min over k of |a - b + k pi|, radians in
// [0, pi/2]. NaN when either is not finite.
double orientation_distance(double a, double b);

struct OrientationError {
  int width = 0, height = 0;
  std::vector<float> error;  // radians in [0, pi/2]; NaN where undefined (no direction, masked)
  double mean = std::numeric_limits<double>::quiet_NaN();  // over the defined pixels, radians
  std::size_t count = 0;                                   // number of defined pixels
};

// Per pixel the distance between `direction` (radians, NaN or any non-finite value where there is
// no direction) and the orientation bin `bins` holds (degrees 0..179 as orientation PNGs store
// them: theta = bin * pi / 180), where the optional `mask` (empty, or one byte per pixel) is above
// 127. All planes are row-major width x height. Throws std::invalid_argument for non-positive
// sizes, planes of the wrong length, or a bin above 179 (naming the pixel).
OrientationError orientation_error(std::span<const float> direction,
                                   std::span<const std::uint8_t> bins, int width, int height,
                                   std::span<const std::uint8_t> mask = {});

// The image direction of `strands` through `camera` at the camera's size: per pixel the direction
// of the strand seen there, NaN where none is, with `occluder` (optional) hiding what lies behind
// it. This is the direction pass of synthetic::render_strand_directions (capsule segments
// `strand_width` pixels wide, `samples` x `samples` supersampling, a 0.5 mm depth bias so roots
// on the occluder show), so for a synthetic capture's own strands, head and camera it is the
// ground truth of its images. Throws std::invalid_argument as that function does.
std::vector<float> strand_direction_image(const Camera& camera, const StrandSetData& strands,
                                          const MeshData* occluder = nullptr,
                                          float strand_width = 1.4f, int samples = 3);

}  // namespace ss
