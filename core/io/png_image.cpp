#include "core/io/png_image.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <type_traits>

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

bool read_header_phase(PngContext* c, PngDepth want, bool bgr, ReadHeader* h) {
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
  const bool sixteen = want == PngDepth::Sixteen || (want == PngDepth::AsStored && depth == 16);
  if (sixteen) {
    if (depth < 16) png_set_expand_16(c->png);
    png_set_swap(c->png);  // PNG samples are big-endian
  } else if (depth == 16) {
    png_set_scale_16(c->png);
  }
  if (bgr && (color & PNG_COLOR_MASK_COLOR)) png_set_bgr(c->png);
  png_set_interlace_handling(c->png);
  png_read_update_info(c->png, c->info);
  h->channels = png_get_channels(c->png, c->info);
  h->bit_depth = png_get_bit_depth(c->png, c->info);
  h->rowbytes = png_get_rowbytes(c->png, c->info);
  return true;
}

// libpng's complaint in the studio's words, with libpng's own text (made printable and short)
// for whoever digs further.
std::string png_problem(const char* message) {
  std::string detail;
  for (const char* p = message; *p && detail.size() < 80; ++p)
    detail += (*p >= 0x20 && *p < 0x7f) ? *p : '?';
  if (detail.rfind("unexpected end of file", 0) == 0) return detail;
  const bool crc = detail.find("CRC") != std::string::npos;
  const bool data = detail.rfind("IDAT", 0) == 0 || detail.find("invalid") != std::string::npos ||
                    detail.find("incorrect") != std::string::npos ||
                    detail.find("too far back") != std::string::npos;
  const char* what = crc    ? "a PNG chunk fails its checksum"
                     : data ? "the compressed PNG image data is damaged"
                            : "malformed PNG";
  return std::string(what) + " (libpng: " + detail + ")";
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

void decode_png_bytes(std::span<const std::uint8_t> bytes, const fs::path& path, PngDepth depth,
                      bool bgr, const std::function<std::uint8_t*(const PngLayout&)>& allocate) {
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
  if (!read_header_phase(&c, depth, bgr, &h))
    throw FileError::at_offset(path, c.pos, png_problem(c.message));
  if (h.raw_bytes > kMaxInflateRatio * bytes.size() + 4096)
    throw FileError(path, "claims " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                              " pixels, more than " + std::to_string(bytes.size()) +
                              " bytes can hold (truncated or malformed)");
  PngLayout layout{static_cast<int>(h.width), static_cast<int>(h.height), h.channels,
                   h.bit_depth / 8};
  if (h.channels < 1 || h.channels > 4 || (h.bit_depth != 8 && h.bit_depth != 16) ||
      h.rowbytes != layout.row_bytes())
    throw FileError(path, "unsupported PNG layout");

  std::uint8_t* base = allocate(layout);
  std::vector<png_bytep> rows(h.height);
  for (png_uint_32 y = 0; y < h.height; ++y)
    rows[y] = base + static_cast<std::size_t>(y) * h.rowbytes;
  if (!read_body_phase(&c, rows.data()))
    throw FileError::at_offset(path, c.pos, png_problem(c.message));
}

template <class Image>
Image read_png(const fs::path& path, bool sixteen) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  Image image;
  decode_png_bytes(bytes, path, sixteen ? PngDepth::Sixteen : PngDepth::Eight, false,
                   [&](const PngLayout& layout) {
                     image.width = layout.width;
                     image.height = layout.height;
                     image.channels = layout.channels;
                     image.pixels.resize(image.expected_size());
                     return reinterpret_cast<std::uint8_t*>(image.pixels.data());
                   });
  return image;
}

// ---- Sliced encoding (PngEncoding::threads): bands of rows filtered and deflated independently
// and concurrently, each band ending on a byte boundary (Z_SYNC_FLUSH) so that their
// concatenation is one zlib stream; each band is an IDAT chunk of its own, the zlib header opens
// the first and the combined Adler-32 closes the last. Any PNG decoder reads the result as it
// reads libpng's.

constexpr std::size_t kSliceBytes = 1 << 20;  // raw bytes per band: a fixed size, so the file
                                              // does not depend on the machine's core count

void put_be32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<std::uint8_t>(v >> shift));
}

// A chunk: length, type, data, CRC of type and data.
std::vector<std::uint8_t> png_chunk(const char* type, const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> out;
  out.reserve(data.size() + 12);
  put_be32(out, static_cast<std::uint32_t>(data.size()));
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(type), 4);
  // A null buffer would restart the CRC (zlib's convention), so an empty chunk skips the call.
  if (!data.empty()) crc = crc32(crc, data.data(), static_cast<uInt>(data.size()));
  put_be32(out, static_cast<std::uint32_t>(crc));
  return out;
}

// Row y filtered (filter type byte first) into `out`; bpp = bytes per pixel.
void filter_row(const std::uint8_t* row, const std::uint8_t* prev, std::size_t n, int bpp,
                PngEncoding::Filter filter, std::uint8_t* out) {
  using F = PngEncoding::Filter;
  const auto b = static_cast<std::size_t>(bpp);
  switch (filter) {
    case F::Sub:
      out[0] = 1;
      for (std::size_t i = 0; i < n; ++i)
        out[1 + i] = static_cast<std::uint8_t>(row[i] - (i >= b ? row[i - b] : 0));
      return;
    case F::Up:
      out[0] = 2;
      for (std::size_t i = 0; i < n; ++i)
        out[1 + i] = static_cast<std::uint8_t>(row[i] - (prev ? prev[i] : 0));
      return;
    case F::Paeth:
      out[0] = 4;
      for (std::size_t i = 0; i < n; ++i) {
        const int a = i >= b ? row[i - b] : 0, u = prev ? prev[i] : 0,
                  c = i >= b && prev ? prev[i - b] : 0;
        const int p = a + u - c, pa = std::abs(p - a), pb = std::abs(p - u), pc = std::abs(p - c);
        const int pred = pa <= pb && pa <= pc ? a : pb <= pc ? u : c;
        out[1 + i] = static_cast<std::uint8_t>(row[i] - pred);
      }
      return;
    case F::None:
    case F::Adaptive:
      out[0] = 0;
      std::memcpy(out + 1, row, n);
      return;
  }
}

struct Slice {
  std::vector<std::uint8_t> idat;  // the whole IDAT chunk
  uLong adler = 1;                 // Adler-32 of the band's filtered bytes
  uLong length = 0;                // how many filtered bytes
  bool ok = false;
};

// Band [y0, y1) of `image` deflated; the first band gets the zlib header, the last ends the
// stream (its Adler-32 is appended by the caller).
void encode_slice(const Image8& image, int y0, int y1, const PngEncoding& e, Slice& slice) {
  const std::size_t n = static_cast<std::size_t>(image.width) * image.channels;
  std::vector<std::uint8_t> raw(static_cast<std::size_t>(y1 - y0) * (n + 1));
  for (int y = y0; y < y1; ++y) {
    const std::uint8_t* row = image.pixels.data() + static_cast<std::size_t>(y) * n;
    filter_row(row, y > 0 ? row - n : nullptr, n, image.channels, e.filter,
               raw.data() + static_cast<std::size_t>(y - y0) * (n + 1));
  }
  z_stream z{};
  if (deflateInit2(&z, e.level, Z_DEFLATED, -15, 8, e.rle ? Z_RLE : Z_DEFAULT_STRATEGY) != Z_OK)
    return;
  std::vector<std::uint8_t> data(8 + 2 + deflateBound(&z, raw.size()) + 16 + 4);
  std::size_t at = 8;  // room for the chunk's length and type
  if (y0 == 0) {
    data[at++] = 0x78;  // deflate, 32 KiB window
    data[at++] = 0x01;  // fastest-level flag; (0x78 * 256 + 0x01) % 31 == 0
  }
  z.next_in = raw.data();
  z.avail_in = static_cast<uInt>(raw.size());
  z.next_out = data.data() + at;
  z.avail_out = static_cast<uInt>(data.size() - at - 4);
  const int rc = deflate(&z, y1 == image.height ? Z_FINISH : Z_SYNC_FLUSH);
  const bool done = y1 == image.height ? rc == Z_STREAM_END : rc == Z_OK && z.avail_in == 0;
  at = data.size() - 4 - z.avail_out;
  deflateEnd(&z);
  if (!done) return;
  slice.adler = adler32(1L, raw.data(), static_cast<uInt>(raw.size()));
  slice.length = static_cast<uLong>(raw.size());
  data.resize(at);
  slice.idat = std::move(data);
  slice.ok = true;
}

// Fills in an IDAT's length, type and CRC.
void finish_idat(Slice& slice) {
  std::vector<std::uint8_t>& d = slice.idat;
  const std::uint32_t length = static_cast<std::uint32_t>(d.size() - 8);
  for (int k = 0; k < 4; ++k) d[k] = static_cast<std::uint8_t>(length >> (24 - 8 * k));
  std::memcpy(d.data() + 4, "IDAT", 4);
  const uLong crc = crc32(0L, d.data() + 4, static_cast<uInt>(d.size() - 4));
  put_be32(d, static_cast<std::uint32_t>(crc));
}

void write_png_sliced(const fs::path& path, const Image8& image, const PngEncoding& e) {
  const std::size_t row_bytes = static_cast<std::size_t>(image.width) * image.channels + 1;
  const int rows = static_cast<int>(std::max<std::size_t>(1, kSliceBytes / row_bytes));
  const int count = (image.height + rows - 1) / rows;
  std::vector<Slice> slices(static_cast<std::size_t>(count));
  std::atomic<int> next{0};
  const auto work = [&] {
    for (int k; (k = next.fetch_add(1)) < count;)
      encode_slice(image, k * rows, std::min(image.height, (k + 1) * rows), e,
                   slices[static_cast<std::size_t>(k)]);
  };
  const int threads = std::min(count, e.threads);
  std::vector<std::thread> helpers;
  for (int t = 1; t < threads; ++t) helpers.emplace_back(work);
  work();
  for (std::thread& t : helpers) t.join();
  uLong adler = 1;
  for (const Slice& s : slices) {
    if (!s.ok) throw FileError(path, "encoding failed: zlib could not deflate the image");
    adler = adler32_combine(adler, s.adler, static_cast<z_off_t>(s.length));
  }
  put_be32(slices.back().idat, static_cast<std::uint32_t>(adler));
  for (Slice& s : slices) finish_idat(s);

  std::vector<std::uint8_t> ihdr;
  put_be32(ihdr, static_cast<std::uint32_t>(image.width));
  put_be32(ihdr, static_cast<std::uint32_t>(image.height));
  static constexpr std::uint8_t kColor[] = {0, 4, 2, 6};  // grey, grey+alpha, RGB, RGBA
  ihdr.insert(ihdr.end(), {8, kColor[image.channels - 1], 0, 0, 0});
  const std::vector<std::uint8_t> head = png_chunk("IHDR", ihdr), end = png_chunk("IEND", {});
  static constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  write_file_atomic(path, [&](std::ostream& out) {
    const auto put = [&out](const std::uint8_t* p, std::size_t n) {
      out.write(reinterpret_cast<const char*>(p), static_cast<std::streamsize>(n));
    };
    put(kSignature, sizeof kSignature);
    put(head.data(), head.size());
    for (const Slice& s : slices) put(s.idat.data(), s.idat.size());
    put(end.data(), end.size());
  });
}

template <class Image>
void write_png_impl(const fs::path& path, const Image& image, int depth,
                    const PngEncoding& encoding, bool sliced = false) {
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
  if constexpr (std::is_same_v<Image, Image8>)
    if (sliced) return write_png_sliced(path, image, encoding);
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

void decode_png(std::span<const std::uint8_t> bytes, const fs::path& name, PngDepth depth, bool bgr,
                const std::function<std::uint8_t*(const PngLayout&)>& allocate) {
  decode_png_bytes(bytes, name, depth, bgr, allocate);
}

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
  if (encoding.threads > 0 && encoding.filter != PngEncoding::Filter::Adaptive) {
    write_png_impl(path, image, 8, encoding, true);
    return;
  }
  write_png_impl(path, image, 8, encoding);
}
void write_png(const fs::path& path, const Image16& image, const PngEncoding& encoding) {
  write_png_impl(path, image, 16, encoding);
}

}  // namespace ss
