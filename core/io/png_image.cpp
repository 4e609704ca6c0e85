#include "core/io/png_image.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"

#include <png.h>
#include <zlib.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

namespace ss {

namespace fs = std::filesystem;

// libpng reports errors by longjmp. Every libpng call that can fail runs inside one of the small
// phase functions below, whose frames hold only trivially destructible locals, so a longjmp never
// skips a C++ destructor; buffers are owned by the callers, which run outside any setjmp.

namespace {

struct PngContext {
  png_structp png = nullptr;
  png_infop info = nullptr;
  const std::uint8_t* data = nullptr;  // reading: the whole file
  std::size_t size = 0, pos = 0;
  std::vector<std::uint8_t>* out = nullptr;  // writing: the encoded file
  char message[256] = {};
};

void on_error(png_structp png, png_const_charp msg) {
  auto* c = static_cast<PngContext*>(png_get_error_ptr(png));
  if (c) std::snprintf(c->message, sizeof(c->message), "%s", msg ? msg : "libpng error");
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

void on_read(png_structp png, png_bytep dst, png_size_t n) {
  auto* c = static_cast<PngContext*>(png_get_io_ptr(png));
  if (n > c->size - c->pos) {
    c->pos = c->size;
    png_error(png, "unexpected end of file (truncated)");
  }
  std::memcpy(dst, c->data + c->pos, n);
  c->pos += n;
}

void on_write(png_structp png, png_bytep data, png_size_t n) {
  auto* c = static_cast<PngContext*>(png_get_io_ptr(png));
  bool ok = true;
  try {
    c->out->insert(c->out->end(), data, data + n);
  } catch (...) {
    ok = false;
  }
  if (!ok) png_error(png, "out of memory");
}

void on_flush(png_structp) {}

struct ReadHeader {
  png_uint_32 width = 0, height = 0;
  std::uint64_t raw_bytes = 0;  // filtered, uncompressed image data the file claims
  int channels = 0, bit_depth = 0;
  std::size_t rowbytes = 0;
};

bool read_header_phase(PngContext* c, bool sixteen, ReadHeader* h) {
  if (setjmp(png_jmpbuf(c->png))) return false;
  png_set_user_limits(c->png, kMaxPngSide, kMaxPngSide);
  png_set_read_fn(c->png, c, on_read);
  png_read_info(c->png, c->info);
  int depth = 0, color = 0, interlace = 0;
  png_get_IHDR(c->png, c->info, &h->width, &h->height, &depth, &color, &interlace, nullptr,
               nullptr);
  // Interlaced files carry up to 7 passes, each with its own filter bytes.
  const std::uint64_t filter_bytes = interlace == PNG_INTERLACE_NONE ? 1 : 7;
  h->raw_bytes = static_cast<std::uint64_t>(h->height) *
                 (static_cast<std::uint64_t>(png_get_rowbytes(c->png, c->info)) + filter_bytes);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(c->png);
  if (color == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(c->png);
  if (png_get_valid(c->png, c->info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(c->png);
  if (sixteen) {
    if (depth < 16) png_set_expand_16(c->png);
    png_set_swap(c->png);  // PNG samples are big-endian
  } else if (depth == 16) {
    png_set_scale_16(c->png);
  }
  png_set_interlace_handling(c->png);
  png_read_update_info(c->png, c->info);
  h->channels = png_get_channels(c->png, c->info);
  h->bit_depth = png_get_bit_depth(c->png, c->info);
  h->rowbytes = png_get_rowbytes(c->png, c->info);
  return true;
}

bool read_body_phase(PngContext* c, png_bytep* rows) {
  if (setjmp(png_jmpbuf(c->png))) return false;
  png_read_image(c->png, rows);
  png_read_end(c->png, nullptr);
  return true;
}

int filter_mask(PngEncoding::Filter f) {
  switch (f) {
    case PngEncoding::Filter::None:
      return PNG_FILTER_NONE;
    case PngEncoding::Filter::Sub:
      return PNG_FILTER_SUB;
    case PngEncoding::Filter::Up:
      return PNG_FILTER_UP;
    case PngEncoding::Filter::Paeth:
      return PNG_FILTER_PAETH;
    case PngEncoding::Filter::Adaptive:
      break;
  }
  return PNG_ALL_FILTERS;
}

bool write_phase(PngContext* c, png_uint_32 width, png_uint_32 height, int depth, int color,
                 const PngEncoding& encoding, png_bytep* rows) {
  if (setjmp(png_jmpbuf(c->png))) return false;
  png_set_write_fn(c->png, c, on_write, on_flush);
  png_set_compression_level(c->png, encoding.level);
  if (encoding.rle) png_set_compression_strategy(c->png, Z_RLE);
  // Adaptive leaves libpng's own choice (all five filters for 8- and 16-bit rows).
  if (encoding.filter != PngEncoding::Filter::Adaptive)
    png_set_filter(c->png, PNG_FILTER_TYPE_BASE, filter_mask(encoding.filter));
  png_set_IHDR(c->png, c->info, width, height, depth, color, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(c->png, c->info);
  if (depth == 16) png_set_swap(c->png);
  png_write_image(c->png, rows);
  png_write_end(c->png, nullptr);
  return true;
}

// Deflate cannot compress better than about 1032:1, so a file cannot hold more image data than
// this; anything claiming more is rejected before the pixel buffer is allocated.
constexpr std::uint64_t kMaxInflateRatio = 1100;

template <class Image>
Image read_png(const fs::path& path, bool sixteen) {
  using Sample = typename decltype(Image::pixels)::value_type;
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  if (bytes.size() < 8 || png_sig_cmp(bytes.data(), 0, 8) != 0)
    throw FileError::at_offset(path, 0, "not a PNG file (bad signature)");

  PngContext c;
  c.data = bytes.data();
  c.size = bytes.size();
  c.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &c, on_error, on_warning);
  if (!c.png) throw FileError(path, "cannot initialise libpng");
  c.info = png_create_info_struct(c.png);
  struct Guard {
    PngContext* c;
    ~Guard() { png_destroy_read_struct(&c->png, c->info ? &c->info : nullptr, nullptr); }
  } guard{&c};
  if (!c.info) throw FileError(path, "cannot initialise libpng");

  ReadHeader h;
  if (!read_header_phase(&c, sixteen, &h)) throw FileError::at_offset(path, c.pos, c.message);
  if (h.raw_bytes > kMaxInflateRatio * bytes.size() + 4096)
    throw FileError(path, "claims " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                              " pixels, more than " + std::to_string(bytes.size()) +
                              " bytes can hold (truncated or malformed)");
  const int expected_depth = sixteen ? 16 : 8;
  if (h.channels < 1 || h.channels > 4 || h.bit_depth != expected_depth ||
      h.rowbytes != static_cast<std::size_t>(h.width) * h.channels * sizeof(Sample))
    throw FileError(path, "unsupported PNG layout");

  Image image;
  image.width = static_cast<int>(h.width);
  image.height = static_cast<int>(h.height);
  image.channels = h.channels;
  image.pixels.resize(image.expected_size());
  std::vector<png_bytep> rows(h.height);
  auto* base = reinterpret_cast<png_bytep>(image.pixels.data());
  for (png_uint_32 y = 0; y < h.height; ++y)
    rows[y] = base + static_cast<std::size_t>(y) * h.rowbytes;
  if (!read_body_phase(&c, rows.data())) throw FileError::at_offset(path, c.pos, c.message);
  return image;
}

template <class Image>
void write_png_impl(const fs::path& path, const Image& image, int depth,
                    const PngEncoding& encoding) {
  if (encoding.level < 0 || encoding.level > 9)
    throw FileError(path,
                    "PNG compression level " + std::to_string(encoding.level) + " is not in 0..9");
  if (image.width <= 0 || image.height <= 0 || image.width > kMaxPngSide ||
      image.height > kMaxPngSide)
    throw FileError(path, "cannot write a " + std::to_string(image.width) + "x" +
                              std::to_string(image.height) + " PNG (sides must be 1.." +
                              std::to_string(kMaxPngSide) + ")");
  if (image.channels < 1 || image.channels > 4)
    throw FileError(
        path, "cannot write a PNG with " + std::to_string(image.channels) + " channels (1 to 4)");
  if (image.pixels.size() != image.expected_size())
    throw FileError(path, "image has " + std::to_string(image.pixels.size()) + " samples, " +
                              std::to_string(image.width) + "x" + std::to_string(image.height) +
                              "x" + std::to_string(image.channels) + " needs " +
                              std::to_string(image.expected_size()));
  static constexpr int kColor[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                   PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
  std::vector<std::uint8_t> encoded;
  encoded.reserve(image.pixels.size() * sizeof(image.pixels[0]) / 2 + 1024);
  PngContext c;
  c.out = &encoded;
  c.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &c, on_error, on_warning);
  if (!c.png) throw FileError(path, "cannot initialise libpng");
  c.info = png_create_info_struct(c.png);
  struct Guard {
    PngContext* c;
    ~Guard() { png_destroy_write_struct(&c->png, c->info ? &c->info : nullptr); }
  } guard{&c};
  if (!c.info) throw FileError(path, "cannot initialise libpng");

  const std::size_t rowbytes =
      static_cast<std::size_t>(image.width) * image.channels * sizeof(image.pixels[0]);
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  // libpng copies each row before transforming it, so the rows are only read.
  auto* base =
      reinterpret_cast<png_bytep>(const_cast<void*>(static_cast<const void*>(image.pixels.data())));
  for (int y = 0; y < image.height; ++y) rows[y] = base + static_cast<std::size_t>(y) * rowbytes;
  if (!write_phase(&c, static_cast<png_uint_32>(image.width),
                   static_cast<png_uint_32>(image.height), depth, kColor[image.channels - 1],
                   encoding, rows.data()))
    throw FileError(path, std::string("encoding failed: ") + c.message);
  write_file_atomic(path, encoded);
}

}  // namespace

Image8 read_png8(const fs::path& path) {
  return read_png<Image8>(path, false);
}
Image16 read_png16(const fs::path& path) {
  return read_png<Image16>(path, true);
}

int png_bit_depth(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open the file");
  // Signature (8), IHDR length (4) and type (4), width (4), height (4), then the bit depth.
  unsigned char header[25] = {};
  in.read(reinterpret_cast<char*>(header), sizeof header);
  const auto got = static_cast<std::uint64_t>(in.gcount());
  if (got < 8 || png_sig_cmp(header, 0, 8) != 0)
    throw FileError::at_offset(path, 0, "not a PNG file (bad signature)");
  if (got < sizeof header)
    throw FileError::at_offset(path, got, "unexpected end of file in the PNG header (truncated)");
  if (std::memcmp(header + 12, "IHDR", 4) != 0)
    throw FileError::at_offset(path, 12, "the first PNG chunk is not IHDR");
  return header[24];
}

void write_png(const fs::path& path, const Image8& image, const PngEncoding& encoding) {
  write_png_impl(path, image, 8, encoding);
}
void write_png(const fs::path& path, const Image16& image, const PngEncoding& encoding) {
  write_png_impl(path, image, 16, encoding);
}

}  // namespace ss
