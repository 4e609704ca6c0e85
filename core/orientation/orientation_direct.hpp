#pragma once
// The straightforward orientation map: every one of the 180 Gabor kernels correlated with the
// band-passed image at every pixel, periodic ("wrap") border, accumulated in double. Slow (about
// 32,000 multiply-adds per pixel); it is the reference the fast method is checked against.
#include "core/io/image_file.hpp"
#include "core/orientation/gabor_bank.hpp"
#include "core/orientation/orientation_map.hpp"

#include <array>

namespace ss {

// The 180 signed responses (band ⊛ g_b)(x, y), b = 0..179, in double, wrap border.
std::array<double, kOrientationBins> orientation_responses(const FloatImage& band, int x, int y);

// The orientation map of a band-passed image, the same conventions and mask handling as
// orientation_map_from_band (bin = first maximum of |response|). `threads` = 0 uses all cores.
OrientationMap orientation_map_direct(const FloatImage& band, const MaskImage* mask = nullptr,
                                      bool keep_peak = false, int threads = 0);

// Variance (eq. 1) of a set of 180 absolute responses around bin `a`, in rad^2; kMaskedVariance
// when they sum to zero.
double orientation_variance(const std::array<double, kOrientationBins>& abs_responses, int a);

}  // namespace ss
