#pragma once
// PNG images in and out (libpng). Pixels are row-major, top row first, channels interleaved:
// 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA. No gamma or colour-space conversion is applied.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <vector>

namespace ss {

struct Image8 {
  int width = 0, height = 0, channels = 0;
  std::vector<std::uint8_t> pixels;

  std::size_t expected_size() const { return static_cast<std::size_t>(width) * height * channels; }
};

struct Image16 {
  int width = 0, height = 0, channels = 0;
  std::vector<std::uint16_t> pixels;

  std::size_t expected_size() const { return static_cast<std::size_t>(width) * height * channels; }
};

// Largest width or height read or written; larger files are rejected before any allocation.
inline constexpr int kMaxPngSide = 16384;

// Reads any PNG as 8 bits per channel: palettes become RGB, transparency chunks an alpha
// channel, 16-bit samples are scaled (v * 255 / 65535, rounded), low bit depths expanded.
// Throws FileError (file@offset where known) on missing, truncated or malformed files.
Image8 read_png8(const std::filesystem::path& path);
// Reads any PNG as 16 bits per channel: 16-bit files (depth maps) exactly, 8-bit samples
// promoted by v * 257 (so 255 -> 65535); otherwise as read_png8.
Image16 read_png16(const std::filesystem::path& path);

// Sample depth of decode_png's output.
enum class PngDepth { Eight, Sixteen, AsStored };  // AsStored: 16 for 16-bit files, else 8

// The decoded layout decode_png asks a buffer for.
struct PngLayout {
  int width = 0, height = 0, channels = 0;
  int bytes_per_sample = 1;  // 1, or 2 (host byte order)
  std::size_t row_bytes() const {
    return static_cast<std::size_t>(width) * channels * bytes_per_sample;
  }
};

// Decodes the PNG file `bytes` (named `name` in errors) as read_png8 / read_png16 do, at the
// depth asked, into the buffer `allocate` returns for the layout (height rows of row_bytes()
// back to back). With `bgr`, colour channels come B, G, R as OpenCV orders them. Every libpng
// failure is a FileError (file@offset) in the studio's words; libpng prints nothing.
void decode_png(std::span<const std::uint8_t> bytes, const std::filesystem::path& name,
                PngDepth depth, bool bgr,
                const std::function<std::uint8_t*(const PngLayout&)>& allocate);

// The bit depth per sample stored in the file's header (1, 2, 4, 8 or 16), read from the first
// 26 bytes only; read_png16 promotes 8-bit files, so callers that need true 16-bit data (depth
// maps) check this first. Throws FileError (file@offset) for missing, short or non-PNG files.
int png_bit_depth(const std::filesystem::path& path);

// How write_png encodes; the file is a standard PNG whatever the choice. The defaults are
// libpng's (zlib level 6, the filter chosen per row among all five), which compress well but
// slowly; level 1 with one fixed filter is several times faster for files a few percent larger.
struct PngEncoding {
  enum class Filter { Adaptive, None, Sub, Up, Paeth };
  int level = 6;  // zlib compression level, 0 (stored) .. 9
  Filter filter = Filter::Adaptive;
  bool rle = false;  // zlib's Z_RLE strategy (matches at distance 1 only): faster, larger
  // 0: one deflate stream through libpng. N >= 1 (8-bit images with a fixed filter): bands of
  // 1 MiB of rows deflated independently on up to N threads and stored as one IDAT chunk each;
  // the bytes do not depend on N, and the file is about 0.1 % larger.
  int threads = 0;
};

// Writes an 8- or 16-bit PNG, atomically. FileError when the image is empty, larger than
// kMaxPngSide, has 0 or more than 4 channels, or its pixel count disagrees with its size, or the
// encoding's level is outside 0..9.
void write_png(const std::filesystem::path& path, const Image8& image,
               const PngEncoding& encoding = {});
void write_png(const std::filesystem::path& path, const Image16& image,
               const PngEncoding& encoding = {});

}  // namespace ss
