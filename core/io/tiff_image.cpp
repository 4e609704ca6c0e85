#include "core/io/tiff_image.hpp"

#include "core/io/file_error.hpp"
#include "core/io/text_words.hpp"

#include <tiffio.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace ss {

namespace fs = std::filesystem;

namespace {

// The file in memory, and the first complaint libtiff made about it.
struct TiffSource {
  std::span<const std::uint8_t> bytes;
  std::uint64_t pos = 0;
  std::string problem;
  bool short_read = false;  // libtiff asked for bytes past the end: the file is cut short
};

tmsize_t on_read(thandle_t h, void* dst, tmsize_t n) {
  auto* s = static_cast<TiffSource*>(h);
  const std::uint64_t left = s->pos < s->bytes.size() ? s->bytes.size() - s->pos : 0;
  const auto count = static_cast<std::uint64_t>(std::max<tmsize_t>(n, 0));
  const std::uint64_t got = std::min(left, count);
  if (got) std::memcpy(dst, s->bytes.data() + s->pos, got);
  if (got < count) s->short_read = true;
  s->pos += got;
  return static_cast<tmsize_t>(got);
}
tmsize_t on_write(thandle_t, void*, tmsize_t) {
  return -1;
}
toff_t on_seek(thandle_t h, toff_t offset, int whence) {
  auto* s = static_cast<TiffSource*>(h);
  const std::uint64_t base = whence == SEEK_CUR ? s->pos : whence == SEEK_END ? s->bytes.size() : 0;
  s->pos = base + offset;
  return s->pos;
}
int on_close(thandle_t) {
  return 0;
}
toff_t on_size(thandle_t h) {
  return static_cast<TiffSource*>(h)->bytes.size();
}
int on_map(thandle_t, void**, toff_t*) {
  return 0;
}
void on_unmap(thandle_t, void*, toff_t) {}

int on_message(TIFF*, void* user, const char* module, const char* format, va_list args) {
  auto* s = static_cast<TiffSource*>(user);
  if (s->problem.empty()) {
    char text[256];
    std::vsnprintf(text, sizeof text, format, args);
    s->problem = (module && *module ? std::string(module) + ": " : std::string()) + text;
  }
  return 1;  // handled: libtiff prints nothing
}

struct TiffCloser {
  void operator()(TIFF* t) const { TIFFClose(t); }
};
using TiffHandle = std::unique_ptr<TIFF, TiffCloser>;

struct Fields {
  std::uint32_t width = 0, height = 0;
  std::uint16_t samples = 1, bits = 1, format = SAMPLEFORMAT_UINT, photometric = 0,
                planar = PLANARCONFIG_CONTIG;
};

Fields read_fields(TIFF* t) {
  Fields f;
  TIFFGetField(t, TIFFTAG_IMAGEWIDTH, &f.width);
  TIFFGetField(t, TIFFTAG_IMAGELENGTH, &f.height);
  TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLESPERPIXEL, &f.samples);
  TIFFGetFieldDefaulted(t, TIFFTAG_BITSPERSAMPLE, &f.bits);
  TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLEFORMAT, &f.format);
  TIFFGetField(t, TIFFTAG_PHOTOMETRIC, &f.photometric);
  TIFFGetFieldDefaulted(t, TIFFTAG_PLANARCONFIG, &f.planar);
  return f;
}

[[noreturn]] void fail(const fs::path& name, const TiffSource& s, const std::string& what) {
  const std::string detail =
      s.problem.empty() ? std::string() : " (libtiff: " + one_line(s.problem, 90) + ")";
  if (s.short_read)
    throw FileError::at_offset(name, s.bytes.size(),
                               "truncated TIFF (its data runs past the end)" + detail);
  throw FileError(name, what + detail);
}

// 8-bit and lower depths through libtiff's RGBA interface, which knows every photometric kind.
void read_rgba(TIFF* t, const Fields& f, const fs::path& name, TiffSource& s,
               const std::function<std::uint8_t*(const TiffLayout&)>& allocate) {
  const int channels = f.samples <= 2 ? 1 : f.samples == 3 ? 3 : 4;
  TiffLayout layout{static_cast<int>(f.width), static_cast<int>(f.height), channels, 1, false};
  std::uint8_t* out = allocate(layout);  // first: it refuses sizes beyond the limit
  std::vector<std::uint32_t> rgba(static_cast<std::size_t>(f.width) * f.height);
  if (!TIFFReadRGBAImageOriented(t, f.width, f.height, rgba.data(), ORIENTATION_TOPLEFT, 0))
    fail(name, s, "cannot decode the TIFF image data");
  for (const std::uint32_t p : rgba) {
    if (channels == 1) {
      *out++ = static_cast<std::uint8_t>(TIFFGetR(p));
      continue;
    }
    *out++ = static_cast<std::uint8_t>(TIFFGetB(p));
    *out++ = static_cast<std::uint8_t>(TIFFGetG(p));
    *out++ = static_cast<std::uint8_t>(TIFFGetR(p));
    if (channels == 4) *out++ = static_cast<std::uint8_t>(TIFFGetA(p));
  }
}

// 16-bit and float samples as stored, strip by strip or tile by tile, into rows of `out`.
void read_raw(TIFF* t, const TiffLayout& layout, const fs::path& name, TiffSource& s,
              std::uint8_t* out) {
  const std::size_t pixel = static_cast<std::size_t>(layout.channels) * layout.bytes_per_sample;
  const bool tiled = TIFFIsTiled(t);
  std::uint32_t block_w = static_cast<std::uint32_t>(layout.width), block_h = 0;
  if (tiled) {
    TIFFGetField(t, TIFFTAG_TILEWIDTH, &block_w);
    TIFFGetField(t, TIFFTAG_TILELENGTH, &block_h);
  } else {
    TIFFGetFieldDefaulted(t, TIFFTAG_ROWSPERSTRIP, &block_h);
    block_h = std::min<std::uint32_t>(std::max<std::uint32_t>(block_h, 1), layout.height);
  }
  if (block_w == 0 || block_h == 0) fail(name, s, "TIFF without a tile or strip size");
  const std::size_t block_bytes = pixel * block_w * block_h;
  if (block_bytes > (std::size_t{256} << 20)) fail(name, s, "TIFF blocks larger than 256 MiB");
  std::vector<std::uint8_t> block(block_bytes);
  for (std::uint32_t y0 = 0; y0 < static_cast<std::uint32_t>(layout.height); y0 += block_h)
    for (std::uint32_t x0 = 0; x0 < static_cast<std::uint32_t>(layout.width); x0 += block_w) {
      const tmsize_t got =
          tiled ? TIFFReadEncodedTile(t, TIFFComputeTile(t, x0, y0, 0, 0), block.data(),
                                      static_cast<tmsize_t>(block_bytes))
                : TIFFReadEncodedStrip(t, TIFFComputeStrip(t, y0, 0), block.data(),
                                       static_cast<tmsize_t>(block_bytes));
      if (got < 0) fail(name, s, "cannot decode the TIFF image data");
      const std::uint32_t rows = std::min(block_h, static_cast<std::uint32_t>(layout.height) - y0);
      const std::uint32_t cols = std::min(block_w, static_cast<std::uint32_t>(layout.width) - x0);
      for (std::uint32_t r = 0; r < rows; ++r)
        std::memcpy(out + ((y0 + r) * static_cast<std::size_t>(layout.width) + x0) * pixel,
                    block.data() + r * pixel * block_w, cols * pixel);
    }
}

// R, G, B (, A) samples of 16 bits to B, G, R (, A), as OpenCV orders them.
void swap_red_blue16(std::uint8_t* data, const TiffLayout& layout) {
  if (layout.channels < 3) return;
  auto* p = reinterpret_cast<std::uint16_t*>(data);
  const std::size_t pixels = static_cast<std::size_t>(layout.width) * layout.height;
  for (std::size_t i = 0; i < pixels; ++i, p += layout.channels) std::swap(p[0], p[2]);
}

}  // namespace

void decode_tiff(std::span<const std::uint8_t> bytes, const fs::path& name,
                 const std::function<std::uint8_t*(const TiffLayout&)>& allocate) {
  TiffSource source{bytes};
  TIFFOpenOptions* options = TIFFOpenOptionsAlloc();
  TIFFOpenOptionsSetErrorHandlerExtR(options, on_message, &source);
  TIFFOpenOptionsSetWarningHandlerExtR(options, on_message, &source);
  TIFFOpenOptionsSetMaxSingleMemAlloc(options, tmsize_t{512} << 20);
  TiffHandle tiff(TIFFClientOpenExt(name.filename().string().c_str(), "rm", &source, on_read,
                                    on_write, on_seek, on_close, on_size, on_map, on_unmap,
                                    options));
  TIFFOpenOptionsFree(options);
  if (!tiff) fail(name, source, "not a readable TIFF");
  source.problem.clear();  // warnings about the header's own tags are not about the pixels
  const Fields f = read_fields(tiff.get());
  if (f.width == 0 || f.height == 0) fail(name, source, "TIFF without pixels");
  // As for PNG: compressed data holds at most about 1100 times its size, so a size the file
  // cannot hold is refused before anything is allocated for it.
  const std::uint64_t raw_bytes = static_cast<std::uint64_t>(f.width) * f.height *
                                  std::max<std::uint16_t>(f.samples, 1) *
                                  std::max<std::uint16_t>(f.bits, 1) / 8;
  if (raw_bytes > 1100 * static_cast<std::uint64_t>(bytes.size()) + 4096)
    fail(name, source,
         "claims " + std::to_string(f.width) + "x" + std::to_string(f.height) +
             " pixels, more than " + std::to_string(bytes.size()) +
             " bytes can hold (truncated or malformed)");
  if (f.bits <= 8 && f.format == SAMPLEFORMAT_UINT) {
    read_rgba(tiff.get(), f, name, source, allocate);
    return;
  }
  const bool grey_or_rgb = f.photometric == PHOTOMETRIC_MINISBLACK ||
                           (f.photometric == PHOTOMETRIC_RGB && f.samples >= 3);
  const bool sixteen = f.bits == 16 && f.format == SAMPLEFORMAT_UINT && f.samples <= 4;
  const bool floating = f.bits == 32 && f.format == SAMPLEFORMAT_IEEEFP && f.samples == 1;
  if (!(sixteen || floating) || !grey_or_rgb || f.planar != PLANARCONFIG_CONTIG)
    fail(name, source,
         "unsupported TIFF layout: " + std::to_string(f.samples) + " samples of " +
             std::to_string(f.bits) + " bits (format " + std::to_string(f.format) +
             "; 8-bit, 16-bit or 32-bit float grey or RGB are read)");
  TiffLayout layout{static_cast<int>(f.width), static_cast<int>(f.height),
                    f.samples == 2 ? 2 : static_cast<int>(f.samples), f.bits / 8, floating};
  std::uint8_t* out = allocate(layout);
  read_raw(tiff.get(), layout, name, source, out);
  if (sixteen) swap_red_blue16(out, layout);
}

}  // namespace ss
