#include "core/io/image_file.hpp"

#include "core/io/jpeg_image.hpp"
#include "core/io/png_image.hpp"
#include "core/io/text_words.hpp"
#include "core/io/tiff_image.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/memory/huge_pages.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <functional>
#include <string>

namespace ss {

namespace fs = std::filesystem;

namespace {

enum class Format { Png, Jpeg, Tiff, Bmp };

const char* format_name(Format f) {
  switch (f) {
    case Format::Png:
      return "PNG";
    case Format::Jpeg:
      return "JPEG";
    case Format::Tiff:
      return "TIFF";
    case Format::Bmp:
      return "BMP";
  }
  return "?";
}

std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         p[3];
}
std::uint32_t le32(const std::uint8_t* p) {
  return (std::uint32_t{p[3]} << 24) | (std::uint32_t{p[2]} << 16) | (std::uint32_t{p[1]} << 8) |
         p[0];
}
std::uint16_t le16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

// The format from the first bytes; the extension is not trusted.
Format sniff(const fs::path& path, const std::vector<std::uint8_t>& b) {
  static const std::uint8_t png_sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (b.size() >= 8 && std::memcmp(b.data(), png_sig, 8) == 0) return Format::Png;
  if (b.size() >= 3 && b[0] == 0xff && b[1] == 0xd8 && b[2] == 0xff) return Format::Jpeg;
  if (b.size() >= 4 && ((b[0] == 'I' && b[1] == 'I' && b[2] == 42 && b[3] == 0) ||
                        (b[0] == 'M' && b[1] == 'M' && b[2] == 0 && b[3] == 42)))
    return Format::Tiff;
  if (b.size() >= 2 && b[0] == 'B' && b[1] == 'M') return Format::Bmp;
  if (b.empty()) throw FileError(path, "empty file, not an image");
  throw FileError(path, "not an image (no PNG, JPEG, TIFF or BMP signature)");
}

void check_side(const fs::path& path, std::uint64_t w, std::uint64_t h) {
  if (w == 0 || h == 0) throw FileError(path, "image has no pixels");
  if (w > static_cast<std::uint64_t>(kMaxImageSide) ||
      h > static_cast<std::uint64_t>(kMaxImageSide))
    throw FileError(path, std::to_string(w) + "x" + std::to_string(h) +
                              " image is larger than the limit of " +
                              std::to_string(kMaxImageSide) + " pixels per side");
}

// Walks the chunks up to IEND, so a file cut short is reported where it ends, before libpng
// (which would print its own message) sees it.
void check_png(const fs::path& path, const std::vector<std::uint8_t>& b) {
  std::size_t at = 8;
  bool header = false;
  while (true) {
    if (at + 8 > b.size())
      throw FileError::at_offset(path, b.size(), "truncated PNG (chunk header cut off)");
    const std::uint64_t length = be32(&b[at]);
    if (length > 0x7fffffffu) throw FileError::at_offset(path, at, "corrupt PNG chunk length");
    const char* type = reinterpret_cast<const char*>(&b[at + 4]);
    if (at + 12 + length > b.size())
      throw FileError::at_offset(
          path, b.size(),
          "truncated PNG (" + quote_token(std::string_view(type, 4)) + " chunk cut off)");
    if (std::memcmp(type, "IHDR", 4) == 0 && length >= 8) {
      header = true;
      check_side(path, be32(&b[at + 8]), be32(&b[at + 12]));
    }
    if (std::memcmp(type, "IEND", 4) == 0) break;
    at += 12 + length;
  }
  if (!header) throw FileError::at_offset(path, 8, "PNG without an IHDR chunk");
}

// Walks the markers; the entropy-coded data after each start-of-scan runs to the next marker.
// libjpeg decodes a file cut short into a grey-filled image without an error, so the end-of-image
// marker is required here.
void check_jpeg(const fs::path& path, const std::vector<std::uint8_t>& b) {
  std::size_t at = 2;
  while (true) {
    if (at + 2 > b.size())
      throw FileError::at_offset(path, b.size(), "truncated JPEG (no end-of-image marker)");
    if (b[at] != 0xff) throw FileError::at_offset(path, at, "corrupt JPEG (marker expected)");
    const std::uint8_t m = b[at + 1];
    if (m == 0xff) {  // fill byte
      ++at;
      continue;
    }
    if (m == 0xd9) return;  // end of image
    if (m == 0x01 || (m >= 0xd0 && m <= 0xd7)) {
      at += 2;
      continue;
    }
    if (at + 4 > b.size())
      throw FileError::at_offset(path, b.size(), "truncated JPEG (segment header cut off)");
    const std::size_t length = (std::size_t{b[at + 2]} << 8) | b[at + 3];
    if (length < 2) throw FileError::at_offset(path, at, "corrupt JPEG segment length");
    if (at + 2 + length > b.size())
      throw FileError::at_offset(path, b.size(), "truncated JPEG (segment cut off)");
    if ((m >= 0xc0 && m <= 0xcf && m != 0xc4 && m != 0xc8 && m != 0xcc) && length >= 7)
      check_side(path, (std::size_t{b[at + 7]} << 8) | b[at + 8],
                 (std::size_t{b[at + 5]} << 8) | b[at + 6]);
    at += 2 + length;
    if (m == 0xda) {  // entropy-coded data up to the next marker that is not a restart
      while (at + 1 < b.size() &&
             !(b[at] == 0xff && b[at + 1] != 0x00 && !(b[at + 1] >= 0xd0 && b[at + 1] <= 0xd7)))
        ++at;
      if (at + 1 >= b.size())
        throw FileError::at_offset(path, b.size(), "truncated JPEG (scan data cut off)");
    }
  }
}

// For uncompressed bitmaps the pixel data's size follows from the header.
// Every field OpenCV's BMP decoder asserts on or reads, checked first: OpenCV prints its own
// failures on stderr. Uncompressed bitmaps only (run-length ones are refused): their data's size
// follows from the header, so once it is there the decoder cannot fail.
void check_bmp(const fs::path& path, const std::vector<std::uint8_t>& b) {
  if (b.size() < 26) throw FileError::at_offset(path, b.size(), "truncated BMP header");
  const std::uint32_t offset = le32(&b[10]);
  const std::uint32_t dib = le32(&b[14]);
  std::int64_t width = 0, height = 0;
  std::uint32_t bpp = 0, compression = 0, colours = 0;
  if (dib == 12) {
    width = le16(&b[18]);
    height = le16(&b[20]);
    bpp = le16(&b[24]);
  } else if (dib >= 40 && dib <= 124) {
    if (b.size() < 54) throw FileError::at_offset(path, b.size(), "truncated BMP header");
    width = static_cast<std::int32_t>(le32(&b[18]));
    height = static_cast<std::int32_t>(le32(&b[22]));
    bpp = le16(&b[28]);
    compression = le32(&b[30]);
    colours = le32(&b[46]);
  } else {
    throw FileError::at_offset(path, 14, "unsupported BMP header size " + std::to_string(dib));
  }
  if (width <= 0 || height == 0) throw FileError::at_offset(path, 18, "BMP without pixels");
  check_side(path, static_cast<std::uint64_t>(width),
             static_cast<std::uint64_t>(std::llabs(height)));
  const bool plain =
      compression == 0 && (bpp == 1 || bpp == 4 || bpp == 8 || bpp == 16 || bpp == 24 || bpp == 32);
  const bool fields = compression == 3 && (bpp == 16 || bpp == 32);
  if (!plain && !fields)
    throw FileError::at_offset(path, 28,
                               "unsupported BMP: " + std::to_string(bpp) +
                                   " bits per pixel, compression " + std::to_string(compression) +
                                   " (uncompressed 1 to 32 bits are read)");
  if (bpp <= 8 && colours > 256)
    throw FileError::at_offset(path, 46, "BMP palette of " + std::to_string(colours) + " colours");
  // The header, the bit-field masks after a 40-byte one, and the palette OpenCV reads.
  const std::uint64_t palette = bpp <= 8 ? 4ull * (colours ? colours : 1u << bpp) : 0;
  const std::uint64_t header = 14ull + dib + (fields && dib == 40 ? 12 : 0) + palette;
  if (header > b.size()) throw FileError::at_offset(path, b.size(), "truncated BMP header");
  const std::uint64_t stride = (static_cast<std::uint64_t>(width) * bpp + 31) / 32 * 4;
  const std::uint64_t need =
      std::uint64_t{offset} + stride * static_cast<std::uint64_t>(std::llabs(height));
  if (offset < 14 + dib || need > b.size())
    throw FileError::at_offset(
        path, b.size(), "truncated BMP (pixel data needs " + std::to_string(need) + " bytes)");
}

using Allocate = std::function<std::uint8_t*(const PngLayout&)>;

// A picture decoded by `decode` (decode_png or decode_jpeg) into a new cv::Mat of the layout it
// asks for; the file's bytes handed to `keep_bytes` when given.
template <class Decode>
cv::Mat decoded(const fs::path& path, std::vector<std::uint8_t>& bytes,
                std::vector<std::uint8_t>* keep_bytes, Decode&& decode) {
  cv::Mat image;
  decode([&](const PngLayout& layout) {
    check_side(path, static_cast<std::uint64_t>(layout.width),
               static_cast<std::uint64_t>(layout.height));
    const int depth = layout.bytes_per_sample == 2 ? CV_16U : CV_8U;
    image.create(layout.height, layout.width, CV_MAKETYPE(depth, layout.channels));
    return image.ptr<std::uint8_t>(0);
  });
  if (keep_bytes) *keep_bytes = std::move(bytes);
  return image;
}

// Decodes the file as stored (no EXIF rotation, all channels, 8 or 16 bits).
cv::Mat decode(const fs::path& path, std::vector<std::uint8_t>* keep_bytes = nullptr) {
  std::vector<std::uint8_t> bytes = read_file_bytes(path);
  const Format format = sniff(path, bytes);
  switch (format) {
    case Format::Png:
      // libpng directly rather than through OpenCV, whose PNG decoder prints libpng's own
      // complaints on stderr: a damaged file becomes one FileError in the studio's words.
      check_png(path, bytes);
      return decoded(path, bytes, keep_bytes, [&](const Allocate& allocate) {
        decode_png(bytes, path, PngDepth::AsStored, true, allocate);
      });
    case Format::Jpeg:
      // libjpeg directly, for the same reason: OpenCV's decoder lets libjpeg print "Corrupt JPEG
      // data: ..." and returns the patched-up picture as if it were whole.
      check_jpeg(path, bytes);
      return decoded(path, bytes, keep_bytes,
                     [&](const Allocate& allocate) { decode_jpeg(bytes, path, allocate); });
    case Format::Bmp:
      check_bmp(path, bytes);
      break;
    case Format::Tiff: {
      // libtiff directly: OpenCV's TIFF decoder prints its own complaints on stderr.
      cv::Mat image;
      decode_tiff(bytes, path, [&](const TiffLayout& layout) {
        check_side(path, static_cast<std::uint64_t>(layout.width),
                   static_cast<std::uint64_t>(layout.height));
        const int depth = layout.floating ? CV_32F : layout.bytes_per_sample == 2 ? CV_16U : CV_8U;
        image.create(layout.height, layout.width, CV_MAKETYPE(depth, layout.channels));
        return image.ptr<std::uint8_t>(0);
      });
      if (keep_bytes) *keep_bytes = std::move(bytes);
      return image;
    }
  }
  cv::Mat image;
  try {
    image = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, bytes.data()),
                         cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw FileError(path,
                    std::string("cannot decode ") + format_name(format) + ": " + one_line(e.err));
  }
  if (image.empty())
    throw FileError(
        path, std::string("cannot decode ") + format_name(format) + " (corrupt or truncated data)");
  check_side(path, image.cols, image.rows);
  if (keep_bytes) *keep_bytes = std::move(bytes);
  return image;
}

std::string depth_name(int depth) {
  switch (depth) {
    case CV_8U:
      return "8-bit unsigned";
    case CV_8S:
      return "8-bit signed";
    case CV_16U:
      return "16-bit unsigned";
    case CV_16S:
      return "16-bit signed";
    case CV_32S:
      return "32-bit integer";
    case CV_32F:
      return "32-bit float";
    case CV_64F:
      return "64-bit float";
    default:
      return "unknown";
  }
}

// Sample (row-major, channel c of pixel i) on the 0-255 scale.
struct Samples {
  const cv::Mat& m;
  double scale;
  double at(int y, int x, int c) const {
    const int ch = m.channels();
    if (m.depth() == CV_8U) return m.ptr<std::uint8_t>(y)[x * ch + c];
    return m.ptr<std::uint16_t>(y)[x * ch + c] * scale;
  }
};

Samples samples_of(const fs::path& path, const cv::Mat& m) {
  if (m.depth() != CV_8U && m.depth() != CV_16U)
    throw FileError(
        path, "unsupported sample type (" + depth_name(m.depth()) + "); expected 8- or 16-bit");
  if (m.channels() < 1 || m.channels() > 4)
    throw FileError(path, "unsupported channel count " + std::to_string(m.channels()));
  return {m, m.depth() == CV_8U ? 1.0 : 1.0 / 257.0};
}

// 8-bit samples to RGB floats row by row (the same values as Samples::at, without its per-sample
// type test: most photos are 8-bit, and a 2048^2 one is 12 M samples).
void copy_rgb8(const cv::Mat& m, float* out) {
  const int ch = m.channels();
  for (int y = 0; y < m.rows; ++y) {
    const std::uint8_t* row = m.ptr<std::uint8_t>(y);
    float* o =
        out + std::size_t{3} * static_cast<std::size_t>(y) * static_cast<std::size_t>(m.cols);
    if (ch <= 2) {  // grey, grey + alpha
      for (int x = 0; x < m.cols; ++x, o += 3) o[0] = o[1] = o[2] = row[x * ch];
    } else {  // OpenCV orders colour channels B, G, R (, A)
      for (int x = 0; x < m.cols; ++x, o += 3) {
        o[0] = row[x * ch + 2];
        o[1] = row[x * ch + 1];
        o[2] = row[x * ch];
      }
    }
  }
}

}  // namespace

bool is_image_file_name(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff" ||
         ext == ".bmp";
}

RgbImage read_rgb_image(const fs::path& path) {
  const cv::Mat m = decode(path);
  const Samples s = samples_of(path, m);
  RgbImage out{m.cols, m.rows, {}};
  // A 2048^2 photo is 48 MB of floats: huge pages spare most of its first-touch faults.
  out.pixels.reserve(3 * out.pixel_count());
  advise_huge_pages(out.pixels.data(), 3 * out.pixel_count() * sizeof(float));
  out.pixels.resize(3 * out.pixel_count());
  const int ch = m.channels();
  if (m.depth() == CV_8U) {
    copy_rgb8(m, out.pixels.data());
    return out;
  }
  std::size_t i = 0;
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x, i += 3) {
      if (ch <= 2) {  // grey, grey + alpha
        out.pixels[i] = out.pixels[i + 1] = out.pixels[i + 2] = static_cast<float>(s.at(y, x, 0));
      } else {  // OpenCV orders colour channels B, G, R (, A)
        out.pixels[i] = static_cast<float>(s.at(y, x, 2));
        out.pixels[i + 1] = static_cast<float>(s.at(y, x, 1));
        out.pixels[i + 2] = static_cast<float>(s.at(y, x, 0));
      }
    }
  return out;
}

MaskImage read_mask_image(const fs::path& path) {
  const cv::Mat m = decode(path);
  const Samples s = samples_of(path, m);
  MaskImage out{m.cols, m.rows, {}};
  out.pixels.resize(out.pixel_count());
  const int ch = m.channels();
  std::size_t i = 0;
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x, ++i) {
      const double v =
          ch <= 2 ? s.at(y, x, 0)
                  : 0.2989 * s.at(y, x, 2) + 0.5870 * s.at(y, x, 1) + 0.1140 * s.at(y, x, 0);
      out.pixels[i] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  return out;
}

FloatImage read_float_tiff(const fs::path& path) {
  std::vector<std::uint8_t> bytes;
  const cv::Mat m = decode(path, &bytes);
  if (sniff(path, bytes) != Format::Tiff) throw FileError(path, "not a TIFF file");
  if (m.depth() != CV_32F || m.channels() != 1)
    throw FileError(path, "expected a single-channel 32-bit float TIFF, found " +
                              std::to_string(m.channels()) + " channel(s) of " +
                              depth_name(m.depth()));
  FloatImage out{m.cols, m.rows, {}};
  out.pixels.resize(out.pixel_count());
  for (int y = 0; y < m.rows; ++y)
    std::memcpy(out.pixels.data() + static_cast<std::size_t>(y) * m.cols, m.ptr<float>(y),
                sizeof(float) * m.cols);
  return out;
}

void write_float_tiff(const fs::path& path, const FloatImage& image) {
  if (image.width <= 0 || image.height <= 0) throw FileError(path, "cannot write an empty image");
  if (image.width > kMaxImageSide || image.height > kMaxImageSide)
    throw FileError(path, "image is larger than the limit of " + std::to_string(kMaxImageSide) +
                              " pixels per side");
  if (image.pixels.size() != image.pixel_count())
    throw FileError(path, std::to_string(image.pixels.size()) + " samples for a " +
                              std::to_string(image.width) + "x" + std::to_string(image.height) +
                              " image");
  const cv::Mat m(image.height, image.width, CV_32FC1, const_cast<float*>(image.pixels.data()));
  std::vector<std::uint8_t> bytes;
  try {
    if (!cv::imencode(".tiff", m, bytes)) throw FileError(path, "TIFF encoding failed");
  } catch (const cv::Exception& e) {
    throw FileError(path, "TIFF encoding failed: " + one_line(e.err));
  }
  write_file_atomic(path, bytes);
}

}  // namespace ss
