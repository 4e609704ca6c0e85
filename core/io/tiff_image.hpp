#pragma once
// TIFF decoding with libtiff, so that a damaged or unsupported TIFF is one FileError in the
// studio's words: libtiff's errors and warnings go to handlers of this file only (thread-safe),
// and OpenCV's decoder, which prints its own complaints on stderr, is not involved.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>

namespace ss {

// The decoded layout decode_tiff asks a buffer for: rows of width * channels samples back to
// back, each sample 1 (8-bit), 2 (16-bit, host order) or 4 bytes (32-bit float).
struct TiffLayout {
  int width = 0, height = 0, channels = 0;
  int bytes_per_sample = 1;
  bool floating = false;  // 32-bit IEEE float samples
  std::size_t row_bytes() const {
    return static_cast<std::size_t>(width) * channels * bytes_per_sample;
  }
};

// Decodes the first image of the TIFF file `bytes` (named `name` in errors) as OpenCV lays it
// out: 8-bit and lower-depth images of any photometric kind (grey, RGB, palette, YCbCr, CMYK,
// any compression libtiff has) as grey (one sample per pixel), B, G, R or B, G, R, A;
// 16-bit unsigned grey or RGB(A) and 32-bit float grey samples as stored (colour as B, G, R).
// Pixels go into the buffer `allocate` returns for the layout. Throws FileError naming the file
// for what libtiff cannot read and for sample layouts other than those.
void decode_tiff(std::span<const std::uint8_t> bytes, const std::filesystem::path& name,
                 const std::function<std::uint8_t*(const TiffLayout&)>& allocate);

}  // namespace ss
