#pragma once
// The first two steps of the Neural Haircut orientation maps: grey conversion and a difference
// of Gaussians band-pass.
#include "core/io/image_file.hpp"

#include <vector>

namespace ss {

inline constexpr double kBandPassLowSigma = 0.4;    // pixels
inline constexpr double kBandPassHighSigma = 10.0;  // pixels

// grey = 0.2989 R + 0.5870 G + 0.1140 B on the 0-255 scale.
FloatImage grey_image(const RgbImage& rgb);

// The normalised 1D Gaussian scipy.ndimage uses with truncate = 4: taps -r..r with
// r = int(4 sigma + 0.5), weights exp(-x^2 / (2 sigma^2)) divided by their sum. sigma > 0.
std::vector<double> gaussian_weights(double sigma);

// Gaussian blur with gaussian_weights along y then x, border "nearest" (edge samples repeat),
// accumulated in double. Returned in double so that differences of blurs keep their precision.
std::vector<double> gaussian_blur(const FloatImage& image, double sigma);

// blur(grey, 0.4) - blur(grey, 10), border "nearest", computed in double and rounded to float
// once. std::invalid_argument for an empty image, a pixel count that disagrees with the size, or
// a non-finite sample. `threads` = 0 uses all cores.
FloatImage band_pass(const FloatImage& grey, int threads = 0);

}  // namespace ss
