#include "core/io/orientation_map_file.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/image_file.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

namespace ss {

namespace fs = std::filesystem;

namespace {

void check_map(const fs::path& path, const OrientationMap& map, bool need_bins,
               bool need_variance) {
  if (map.width <= 0 || map.height <= 0) throw FileError(path, "cannot write an empty map");
  const std::size_t n = map.pixel_count();
  if ((need_bins && map.bins.size() != n) || (need_variance && map.variance.size() != n))
    throw FileError(path, "map arrays disagree with its size " + std::to_string(map.width) + "x" +
                              std::to_string(map.height));
  if (need_bins)
    for (std::size_t i = 0; i < n; ++i)
      if (map.bins[i] >= kOrientationBins)
        throw FileError(path, "bin " + std::to_string(map.bins[i]) + " at pixel (" +
                                  std::to_string(i % map.width) + ", " +
                                  std::to_string(i / map.width) + ") is not in 0..179");
}

std::string pixel_text(std::size_t i, int width) {
  return "(" + std::to_string(i % width) + ", " + std::to_string(i / width) + ")";
}

// Level 1 with zlib's run-length strategy: 4-5x faster than libpng's defaults, and on orientation
// maps no larger (bench_orientation, BM_PngEncoding); bins change little from one row to the
// next. Bands of rows are deflated on every core: the last photo of a batch is written while
// nothing else runs.
PngEncoding fast_encoding(PngEncoding::Filter filter) {
  return {1, filter, true, static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))};
}

// A baseline TIFF header (one IFD, tags in ascending order as TIFF 6.0 requires) for an
// uncompressed single-channel 32-bit float image in the host's byte order, strips of `rows`
// rows, the pixels following the header. The same tags as OpenCV's encoder writes.
std::vector<std::uint8_t> float_tiff_header(std::uint32_t width, std::uint32_t height,
                                            std::uint32_t rows) {
  const std::uint32_t strips = (height + rows - 1) / rows, row_bytes = 4 * width;
  constexpr std::uint16_t kEntries = 11;
  const std::uint32_t ifd_end = 8 + 2 + 12 * kEntries + 4;
  const std::uint32_t offsets_at = ifd_end, counts_at = ifd_end + 4 * strips;
  const std::uint32_t data_at = strips > 1 ? counts_at + 4 * strips : ifd_end;
  std::vector<std::uint8_t> h;
  auto put = [&h](auto v) {
    const auto* b = reinterpret_cast<const std::uint8_t*>(&v);
    h.insert(h.end(), b, b + sizeof v);
  };
  const bool little = std::endian::native == std::endian::little;
  h.push_back(little ? 'I' : 'M');
  h.push_back(little ? 'I' : 'M');
  put(std::uint16_t{42});
  put(std::uint32_t{8});
  put(kEntries);
  auto entry = [&](std::uint16_t tag, std::uint16_t type, std::uint32_t count, std::uint32_t v) {
    put(tag);
    put(type);
    put(count);
    if (type == 3 && count == 1) {  // a SHORT sits in the first two bytes of the value field
      put(static_cast<std::uint16_t>(v));
      put(std::uint16_t{0});
    } else {
      put(v);
    }
  };
  constexpr std::uint16_t kShort = 3, kLong = 4;
  entry(256, kLong, 1, width);                                   // ImageWidth
  entry(257, kLong, 1, height);                                  // ImageLength
  entry(258, kShort, 1, 32);                                     // BitsPerSample
  entry(259, kShort, 1, 1);                                      // Compression: none
  entry(262, kShort, 1, 1);                                      // Photometric: black is zero
  entry(273, kLong, strips, strips > 1 ? offsets_at : data_at);  // StripOffsets
  entry(277, kShort, 1, 1);                                      // SamplesPerPixel
  entry(278, kLong, 1, rows);                                    // RowsPerStrip
  entry(279, kLong, strips, strips > 1 ? counts_at : rows * row_bytes);  // StripByteCounts
  entry(284, kShort, 1, 1);  // PlanarConfiguration: chunky
  entry(339, kShort, 1, 3);  // SampleFormat: IEEE float
  put(std::uint32_t{0});     // no further IFD
  if (strips > 1) {
    for (std::uint32_t s = 0; s < strips; ++s) put(data_at + s * rows * row_bytes);
    for (std::uint32_t s = 0; s < strips; ++s) put(std::min(rows, height - s * rows) * row_bytes);
  }
  return h;
}

// x in [0, 255] rounded half away from zero, as std::lround does, without its library call.
std::uint8_t round_byte(float x) {
  int t = static_cast<int>(x);
  if (x - static_cast<float>(t) >= 0.5f) ++t;  // exact: x and t are within 1 of each other
  return static_cast<std::uint8_t>(t);
}

// Floats ordered as their keys: sign flipped for positives, every bit for negatives.
std::uint32_t order_key(float v) {
  const auto b = std::bit_cast<std::uint32_t>(v);
  return b & 0x80000000u ? ~b : b | 0x80000000u;
}

// The k-th smallest (0-based) of the non-NaN values, the value std::nth_element picks, by two
// passes of a radix histogram (high then low 16 bits of the key) instead of partitioning.
float kth_smallest(const std::vector<float>& values, std::size_t k) {
  std::vector<std::uint32_t> count(1 << 16, 0);
  for (float v : values)
    if (!std::isnan(v)) ++count[order_key(v) >> 16];
  std::uint32_t high = 0;
  while (k >= count[high]) k -= count[high++];
  std::fill(count.begin(), count.end(), 0);
  for (float v : values)
    if (!std::isnan(v))
      if (const std::uint32_t key = order_key(v); key >> 16 == high) ++count[key & 0xFFFFu];
  std::uint32_t low = 0;
  while (k >= count[low]) k -= count[low++];
  const std::uint32_t key = high << 16 | low;
  return std::bit_cast<float>(key & 0x80000000u ? key & 0x7FFFFFFFu : ~key);
}

}  // namespace

void write_orientation_png(const fs::path& path, const OrientationMap& map) {
  check_map(path, map, true, false);
  write_png(path, Image8{map.width, map.height, 1, map.bins},
            fast_encoding(PngEncoding::Filter::Up));
}

void write_variance_tiff(const fs::path& path, const OrientationMap& map) {
  check_map(path, map, false, true);
  const std::uint64_t bytes = 4 * static_cast<std::uint64_t>(map.pixel_count());
  // Classic TIFF addresses 32-bit offsets: 32767^2 floats still fit, 32768^2 do not.
  if (bytes > std::numeric_limits<std::uint32_t>::max() - (1u << 24))
    throw FileError(path, "a " + std::to_string(map.width) + "x" + std::to_string(map.height) +
                              " float map is too large for a TIFF file");
  // Strips of about 64 KiB, as libtiff suggests; the pixels are written straight from the map.
  const auto width = static_cast<std::uint32_t>(map.width);
  const std::uint32_t rows = std::max<std::uint32_t>(1, 65536 / (4 * width));
  const std::vector<std::uint8_t> header =
      float_tiff_header(width, static_cast<std::uint32_t>(map.height), rows);
  write_file_atomic(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(header.data()),
              static_cast<std::streamsize>(header.size()));
    out.write(reinterpret_cast<const char*>(map.variance.data()),
              static_cast<std::streamsize>(bytes));
  });
}

Image8 orientation_preview(const OrientationMap& map) {
  try {
    check_map("orientation preview", map, true, true);
  } catch (const FileError& e) {
    throw std::invalid_argument(e.what());
  }
  const std::size_t n = map.pixel_count();
  // Log confidence once per pixel (NaN marks the pixels without orientation).
  std::vector<float> log_conf(n);
  std::size_t valid = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float var = map.variance[i];
    const bool has = var < kMaskedVariance;
    log_conf[i] =
        has ? -2.0f * std::log(std::max(var, 1e-30f)) : std::numeric_limits<float>::quiet_NaN();
    valid += has;
  }
  float lo = 0.0f, hi = 0.0f;
  if (valid > 0) {
    const auto rank = [&](double q) {
      return static_cast<std::size_t>(q * static_cast<double>(valid - 1));
    };
    lo = kth_smallest(log_conf, rank(0.02));
    hi = kth_smallest(log_conf, rank(0.98));
  }
  // HSV with S = 1 for each bin: the hue sector of the half-turn angle.
  float hue[kOrientationBins][3];
  for (int b = 0; b < kOrientationBins; ++b) {
    const float h = static_cast<float>(b) / kOrientationBins * 6.0f;
    const int sector = static_cast<int>(h) % 6;
    const float f = h - std::floor(h);
    const float rgb[6][3] = {{1, f, 0},     {1 - f, 1, 0}, {0, 1, f},
                             {0, 1 - f, 1}, {f, 0, 1},     {1, 0, 1 - f}};
    std::copy(rgb[sector], rgb[sector] + 3, hue[b]);
  }
  Image8 out{map.width, map.height, 3, std::vector<std::uint8_t>(3 * n, 0)};
  for (std::size_t i = 0; i < n; ++i) {
    const float lc = log_conf[i];
    if (std::isnan(lc)) continue;
    const float v = hi > lo ? std::clamp((lc - lo) / (hi - lo), 0.0f, 1.0f) : 1.0f;
    const float* rgb = hue[map.bins[i]];
    for (int c = 0; c < 3; ++c) out.pixels[3 * i + c] = round_byte(255.0f * v * rgb[c]);
  }
  return out;
}

void write_orientation_preview(const fs::path& path, const OrientationMap& map) {
  check_map(path, map, true, true);
  write_png(path, orientation_preview(map), fast_encoding(PngEncoding::Filter::None));
}

OrientationMap read_orientation_png(const fs::path& path) {
  const Image8 image = read_png8(path);
  if (image.channels != 1)
    throw FileError(path, "expected an 8-bit grey orientation PNG, found " +
                              std::to_string(image.channels) + " channels");
  OrientationMap map;
  map.width = image.width;
  map.height = image.height;
  map.bins = image.pixels;
  for (std::size_t i = 0; i < map.bins.size(); ++i)
    if (map.bins[i] >= kOrientationBins)
      throw FileError(path, "value " + std::to_string(map.bins[i]) + " at pixel " +
                                pixel_text(i, map.width) +
                                " is not an orientation bin (0..179 degrees)");
  return map;
}

OrientationMap read_orientation_map(const fs::path& orientation_png,
                                    const fs::path& variance_tiff) {
  OrientationMap map = read_orientation_png(orientation_png);
  const FloatImage var = read_float_tiff(variance_tiff);
  if (var.width != map.width || var.height != map.height)
    throw FileError(variance_tiff,
                    "variance is " + std::to_string(var.width) + "x" + std::to_string(var.height) +
                        ", the orientation map " + orientation_png.string() + " is " +
                        std::to_string(map.width) + "x" + std::to_string(map.height));
  for (std::size_t i = 0; i < var.pixels.size(); ++i)
    if (!std::isfinite(var.pixels[i]) || var.pixels[i] < 0.0f)
      throw FileError(variance_tiff, "variance " + std::to_string(var.pixels[i]) + " at pixel " +
                                         pixel_text(i, var.width) +
                                         " is not a finite non-negative number");
  map.variance = var.pixels;
  return map;
}

}  // namespace ss
