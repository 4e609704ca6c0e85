#pragma once
// 2D orientation maps the Neural Haircut way (grey, difference of Gaussians, 180 Gabor filters,
// argmax bin, variance of seed 000 eq. 1), computed fast enough for multi-megapixel photos.
//
// Conventions: bin b in 0..179 is the angle theta = b degrees = b * pi / 180; the strand direction
// in the image is (sin theta, cos theta) with x right and y down, so 0 is vertical and 90
// horizontal. Responses F_b = |band ⊛ g_b| with a periodic ("wrap") border, exactly as the
// reference. Variance = sum_b F_b d(a, b)^2 / sum_b F_b in rad^2, d the pi-periodic angle
// distance to the chosen bin a.
//
// Method: the kernels are point-symmetric, and mirroring x or swapping x and y maps the bank onto
// itself (g_b(-x, y) = g_{180-b}(x, y), g_b(y, x) = g_{90-b}(x, y)). Splitting each kernel into
// the four parts that transform like the characters of that symmetry group, and summing the image
// samples over each orbit of offsets once per pixel (137 signed sums), the 180 correlations become
// one product of a 180 x 137 matrix (skipping where a kernel does not reach) with those sums,
// about 5,600 multiply-adds per pixel instead of the direct method's 32,900, then sums and
// differences giving the four bins b, 180-b, 90-b, 90+b. No approximation: it is evaluated in
// float with vector instructions (AVX-512, AVX2 or SSE2, chosen at run time) over tiles with TBB.
// The responses are the exact ones up to float rounding; a pixel whose best bins lie within a
// bound of that rounding is settled by re-evaluating those bins in double (see tie_tolerance).
#include "core/io/image_file.hpp"
#include "core/orientation/gabor_bank.hpp"
#include "core/simd/simd_level.hpp"

#include <cstdint>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace ss {

// Variance given to masked pixels and to pixels without any response (a band-passed patch that
// is exactly zero): (pi/2)^2, the largest d^2, above any value eq. 1 gives (about 2.13 at most),
// so confidence 1/Var^2 is lowest there.
inline constexpr float kMaskedVariance =
    static_cast<float>(std::numbers::pi * std::numbers::pi / 4.0);

struct OrientationMap {
  int width = 0, height = 0;
  std::vector<std::uint8_t> bins;  // degrees 0..179, row-major, top row first
  std::vector<float> variance;     // rad^2
  std::vector<float> peak;         // F at the chosen bin; empty unless asked for

  std::size_t pixel_count() const { return static_cast<std::size_t>(width) * height; }
};

struct OrientationOptions {
  // Optional mask of the image's size; pixels with value <= 127 get bin 0, variance
  // kMaskedVariance and peak 0, and are not computed.
  const MaskImage* mask = nullptr;
  int threads = 0;         // 0 = all cores
  int tile_size = 128;     // side of the square tiles processed as one task, pixels (>= 16)
  bool keep_peak = false;  // fill OrientationMap::peak
  // Near-ties: where float rounding could reorder the best bins by more than tie_tolerance
  // (relative to the maximum), the candidate bins are re-evaluated in double, so the bin equals
  // the direct method's unless its two best responses are within tie_tolerance of each other.
  // tie_tolerance = 0 settles every possible reordering (the bin then equals the direct method's
  // except for differences of double rounding). settle_ties = false skips this (to measure the
  // float path alone).
  double tie_tolerance = 1e-4;
  bool settle_ties = true;
  SimdLevel simd = SimdLevel::Best;  // capped at what the CPU supports
  // Called from the calling thread with the fraction done; returning false cancels, and the
  // function then throws OrientationCancelled.
  std::function<bool(double)> progress;
};

struct OrientationCancelled : std::runtime_error {
  OrientationCancelled() : std::runtime_error("orientation map cancelled") {}
};

// The orientation map of a photo: grey, band_pass, then the filter bank (see above).
// std::invalid_argument for an empty or inconsistent image, non-finite samples, a mask of another
// size or a bad tile size.
OrientationMap compute_orientation_map(const RgbImage& image,
                                       const OrientationOptions& options = {});
// The same from an already band-passed image (the output of band_pass).
OrientationMap orientation_map_from_band(const FloatImage& band,
                                         const OrientationOptions& options = {});

// The bound assumed for the float rounding of the fast path's responses, relative to
// ||patch||_2 * max_b ||g_b||_2 (patch = the band over the 17x17 window around the pixel, read
// periodically): near-ties are looked for within twice this. It is an empirical bound with a
// safety factor (see orientation_map.cpp); exposed so tests can check it against measured errors.
double orientation_float_error_bound();

}  // namespace ss
