#pragma once
// Image quality between a render and a reference: PSNR and SSIM (Wang, Bovik, Sheikh and
// Simoncelli 2004), optionally inside a mask. See docs/image-metrics.md.
//
// Channels: two grey images (1 or 2 channels) compare their grey channel; otherwise both are
// taken as RGB (grey replicated), alpha is ignored. With ImageChannels::PerChannel (default)
// PSNR is over all R, G, B values and SSIM is the mean of the three channels' SSIM; with
// ImageChannels::Luminance both are computed on Y = 0.2989 R + 0.5870 G + 0.1140 B (the weights
// of MATLAB's rgb2gray, which Wang et al.'s reference code applies).
// SSIM: 11 x 11 Gaussian window, sigma 1.5, normalised to sum 1; C1 = (0.01 L)^2, C2 =
// (0.03 L)^2 with L = 255; statistics over every window that lies wholly inside the image (the
// 'valid' filtering of the reference code), averaged over the windows whose centre pixel is in
// the mask. PSNR = 10 log10(255^2 / MSE), +infinity for identical pixels, over masked pixels.
#include "core/io/png_image.hpp"

#include <cstddef>
#include <vector>

namespace ss {

enum class ImageChannels { PerChannel, Luminance };

struct ImageQuality {
  double mse = 0;           // mean squared difference over the compared values, 0-255 scale
  double psnr_db = 0;       // +infinity when mse == 0
  double ssim = 1;          // in [-1, 1]
  std::size_t pixels = 0;   // pixels compared by PSNR (inside the mask)
  std::size_t windows = 0;  // SSIM windows averaged
  int channels = 0;         // channels compared: 1 (grey or luminance) or 3
};

// PSNR and SSIM of `test` against `reference`. A mask (any channel count; a pixel is inside when
// its first channel is above 127) must have the images' size. Throws std::invalid_argument for
// empty images or images whose pixel count disagrees with their size, different sizes, images
// smaller than 11 x 11, a mask of another size, or a mask that leaves no pixel (or no window
// centre) inside.
ImageQuality compare_image_quality(const Image8& reference, const Image8& test,
                                   const Image8* mask = nullptr,
                                   ImageChannels channels = ImageChannels::PerChannel);

// PSNR in dB (compare_image_quality(...).psnr_db).
double psnr(const Image8& reference, const Image8& test, const Image8* mask = nullptr,
            ImageChannels channels = ImageChannels::PerChannel);
// SSIM (compare_image_quality(...).ssim).
double ssim(const Image8& reference, const Image8& test, const Image8* mask = nullptr,
            ImageChannels channels = ImageChannels::PerChannel);

// SSIM map of two single-channel planes (row-major, values on the 0-255 scale): one value per
// window position, (width - 10) x (height - 10), the window centred at (x + 5, y + 5). Throws
// std::invalid_argument for planes smaller than 11 x 11 or of the wrong size.
std::vector<double> ssim_map(const std::vector<double>& a, const std::vector<double>& b, int width,
                             int height);

}  // namespace ss
