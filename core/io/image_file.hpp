#pragma once
// Photographs, masks and single-channel float images in and out, through OpenCV's codecs.
//
// Pixels are row-major, top row first. Photos are read as stored: EXIF orientation is ignored,
// so the pixel grid is the one camera calibrations (COLMAP) refer to.
#include <cstdint>
#include <filesystem>
#include <vector>

namespace ss {

// An RGB image with float samples on the 0-255 scale, channels interleaved (R, G, B).
struct RgbImage {
  int width = 0, height = 0;
  std::vector<float> pixels;  // 3 * width * height

  std::size_t pixel_count() const { return static_cast<std::size_t>(width) * height; }
};

// A single-channel float image (grey levels, band-passed images, variance maps).
struct FloatImage {
  int width = 0, height = 0;
  std::vector<float> pixels;  // width * height

  std::size_t pixel_count() const { return static_cast<std::size_t>(width) * height; }
  float at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

// An 8-bit grey mask; a value above 127 is inside.
struct MaskImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // width * height

  std::size_t pixel_count() const { return static_cast<std::size_t>(width) * height; }
  bool inside(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x] > 127; }
};

// Largest width or height accepted when reading.
inline constexpr int kMaxImageSide = 32768;

// True for the extensions read_rgb_image understands (.png .jpg .jpeg .tif .tiff .bmp, any case).
bool is_image_file_name(const std::filesystem::path& path);

// Reads a PNG, JPEG, TIFF or BMP photo, 8 or 16 bits per sample, grey, grey+alpha, RGB or RGBA,
// as RGB on the 0-255 scale (16-bit samples divided by 257; grey copied to R, G and B; alpha
// dropped). Throws FileError naming the file when it is missing, is not an image, is truncated
// (file@offset where the data ends early) or uses an unsupported sample type.
RgbImage read_rgb_image(const std::filesystem::path& path);

// Reads a mask as 8-bit grey from the same formats: colour masks are converted with the
// orientation-map grey weights 0.2989 R + 0.5870 G + 0.1140 B (rounded), 16-bit values divided by
// 257. FileError as read_rgb_image.
MaskImage read_mask_image(const std::filesystem::path& path);

// Reads a single-channel 32-bit float TIFF (as written by write_float_tiff or cv::imwrite).
// FileError when the file is missing or truncated, is not a TIFF, or has another sample type or
// channel count.
FloatImage read_float_tiff(const std::filesystem::path& path);

// Writes a single-channel 32-bit float TIFF, atomically (temporary file, fsync, rename). FileError
// on an empty image, a pixel count that disagrees with the size, or an I/O failure.
void write_float_tiff(const std::filesystem::path& path, const FloatImage& image);

}  // namespace ss
