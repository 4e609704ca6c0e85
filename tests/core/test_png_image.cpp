#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/png_image.hpp"
#include "core/io/project_file.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <string>

namespace fs = std::filesystem;

namespace ss {
namespace {

fs::path out_dir() {
  // One folder per test: ctest runs the tests of this file as parallel processes.
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = test::output_dir("png_image") / (info ? info->name() : "shared");
  fs::create_directories(dir);
  return dir;
}

void spit(const fs::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

Image8 random_image8(int w, int h, int channels, unsigned seed) {
  std::mt19937 rng(seed);
  Image8 im{w, h, channels, {}};
  im.pixels.resize(im.expected_size());
  for (auto& p : im.pixels) p = static_cast<std::uint8_t>(rng());
  return im;
}

// PNG files assembled by hand (stored deflate blocks), to exercise colour types and hostile
// headers that write_png never produces.
void put_be32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}

void put_chunk(std::vector<std::uint8_t>& out, const char* type,
               const std::vector<std::uint8_t>& data) {
  put_be32(out, static_cast<std::uint32_t>(data.size()));
  std::vector<std::uint8_t> body(type, type + 4);
  body.insert(body.end(), data.begin(), data.end());
  out.insert(out.end(), body.begin(), body.end());
  put_be32(out, crc32(body));
}

std::vector<std::uint8_t> zlib_stored(const std::vector<std::uint8_t>& raw) {
  std::vector<std::uint8_t> z = {0x78, 0x01};
  std::size_t at = 0;
  do {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - at);
    z.push_back(at + n == raw.size() ? 1 : 0);
    z.push_back(static_cast<std::uint8_t>(n));
    z.push_back(static_cast<std::uint8_t>(n >> 8));
    z.push_back(static_cast<std::uint8_t>(~n));
    z.push_back(static_cast<std::uint8_t>(~n >> 8));
    z.insert(z.end(), raw.begin() + static_cast<std::ptrdiff_t>(at),
             raw.begin() + static_cast<std::ptrdiff_t>(at + n));
    at += n;
  } while (at < raw.size());
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  put_be32(z, (b << 16) | a);
  return z;
}

std::vector<std::uint8_t> handmade_png(std::uint32_t w, std::uint32_t h, int depth, int color,
                                       const std::vector<std::uint8_t>& scanlines,
                                       const std::vector<std::uint8_t>& plte = {},
                                       const std::vector<std::uint8_t>& trns = {}) {
  std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  std::vector<std::uint8_t> ihdr;
  put_be32(ihdr, w);
  put_be32(ihdr, h);
  ihdr.push_back(static_cast<std::uint8_t>(depth));
  ihdr.push_back(static_cast<std::uint8_t>(color));
  ihdr.insert(ihdr.end(), {0, 0, 0});
  put_chunk(png, "IHDR", ihdr);
  if (!plte.empty()) put_chunk(png, "PLTE", plte);
  if (!trns.empty()) put_chunk(png, "tRNS", trns);
  put_chunk(png, "IDAT", zlib_stored(scanlines));
  put_chunk(png, "IEND", {});
  return png;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const FileError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no FileError";
  return "";
}

}  // namespace

TEST(PngImage, RoundTripsEightBitImages) {
  for (int channels = 1; channels <= 4; ++channels) {
    SCOPED_TRACE(channels);
    const Image8 image = random_image8(37, 23, channels, 10 + channels);
    const fs::path path = out_dir() / ("rt8_" + std::to_string(channels) + ".png");
    write_png(path, image);
    const Image8 back = read_png8(path);
    EXPECT_EQ(back.width, 37);
    EXPECT_EQ(back.height, 23);
    EXPECT_EQ(back.channels, channels);
    EXPECT_EQ(back.pixels, image.pixels);
    // Promoted to 16 bits, every sample is v * 257.
    const Image16 wide = read_png16(path);
    ASSERT_EQ(wide.pixels.size(), image.pixels.size());
    for (std::size_t i = 0; i < image.pixels.size(); ++i)
      ASSERT_EQ(wide.pixels[i], image.pixels[i] * 257);
  }
}

TEST(PngImage, RoundTripsSixteenBitGreyExactly) {
  Image16 depth{64, 48, 1, {}};
  depth.pixels.resize(depth.expected_size());
  for (std::size_t i = 0; i < depth.pixels.size(); ++i)
    depth.pixels[i] = static_cast<std::uint16_t>(i * 21 + (i % 7) * 9001);  // both bytes vary
  depth.pixels[0] = 0;
  depth.pixels[1] = 65535;
  depth.pixels[2] = 0x0102;
  const fs::path path = out_dir() / "depth16.png";
  write_png(path, depth);
  const Image16 back = read_png16(path);
  EXPECT_EQ(back.width, 64);
  EXPECT_EQ(back.channels, 1);
  EXPECT_EQ(back.pixels, depth.pixels);

  const Image8 narrow = read_png8(path);
  ASSERT_EQ(narrow.pixels.size(), depth.pixels.size());
  for (std::size_t i = 0; i < depth.pixels.size(); ++i)
    ASSERT_EQ(narrow.pixels[i], (depth.pixels[i] * 255 + 32767) / 65535) << i;

  Image16 rgba{5, 4, 4, {}};
  rgba.pixels.resize(rgba.expected_size());
  for (std::size_t i = 0; i < rgba.pixels.size(); ++i)
    rgba.pixels[i] = static_cast<std::uint16_t>(65535 - i * 997);
  write_png(out_dir() / "rgba16.png", rgba);
  EXPECT_EQ(read_png16(out_dir() / "rgba16.png").pixels, rgba.pixels);
}

TEST(PngImage, ExpandsPalettesLowBitDepthsAndTransparency) {
  // 2x2 palette image with a transparent entry.
  const std::vector<std::uint8_t> plte = {255, 0, 0, 0, 255, 0, 0, 0, 255};
  const std::vector<std::uint8_t> rows = {0, 0, 1, 0, 2, 1};
  spit(out_dir() / "palette.png", handmade_png(2, 2, 8, 3, rows, plte, {255, 128}));
  const Image8 p = read_png8(out_dir() / "palette.png");
  ASSERT_EQ(p.channels, 4);
  EXPECT_EQ(p.pixels, (std::vector<std::uint8_t>{255, 0, 0, 255, 0, 255, 0, 128,  //
                                                 0, 0, 255, 255, 0, 255, 0, 128}));
  // 1-bit grey, 10 pixels wide: 0/1 become 0/255.
  spit(out_dir() / "bits.png", handmade_png(10, 1, 1, 0, {0, 0b10110000, 0b01000000}));
  const Image8 g = read_png8(out_dir() / "bits.png");
  ASSERT_EQ(g.channels, 1);
  EXPECT_EQ(g.pixels, (std::vector<std::uint8_t>{255, 0, 255, 255, 0, 0, 0, 0, 0, 255}));
  const Image16 g16 = read_png16(out_dir() / "bits.png");
  EXPECT_EQ(g16.pixels[0], 65535);
  EXPECT_EQ(g16.pixels[1], 0);
}

TEST(PngImage, TruncatedFilesThrow) {
  const fs::path good = out_dir() / "truncate_me.png";
  write_png(good, random_image8(40, 30, 3, 99));
  const std::vector<std::uint8_t> bytes = read_file_bytes(good);
  const fs::path cut = out_dir() / "truncated.png";
  for (std::size_t n = 0; n < bytes.size(); n += (n < 64 ? 1 : 37)) {
    SCOPED_TRACE(n);
    spit(cut, {bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n)});
    const std::string message = error_of([&] { read_png8(cut); });
    EXPECT_NE(message.find(cut.string()), std::string::npos) << message;
    EXPECT_THROW(read_png16(cut), FileError);
  }
  spit(cut, {bytes.begin(), bytes.end() - 5});
  EXPECT_NE(error_of([&] { read_png8(cut); }).find("truncated"), std::string::npos);
}

TEST(PngImage, CorruptAndHostileFilesThrow) {
  const fs::path good = out_dir() / "corrupt_me.png";
  write_png(good, random_image8(40, 30, 4, 5));
  std::vector<std::uint8_t> bytes = read_file_bytes(good);
  bytes[bytes.size() / 2] ^= 0x40;  // inside IDAT: a CRC error
  spit(out_dir() / "corrupt.png", bytes);
  EXPECT_THROW(read_png8(out_dir() / "corrupt.png"), FileError);

  // Sides beyond the limit are refused from the header alone.
  spit(out_dir() / "wide.png", handmade_png(kMaxPngSide + 1, 1, 8, 0, {0, 0}));
  EXPECT_THROW(read_png8(out_dir() / "wide.png"), FileError);
  // Within the limit, but a few hundred bytes cannot hold 16384 x 16384 RGBA pixels.
  spit(out_dir() / "huge.png", handmade_png(16384, 16384, 8, 6, std::vector<std::uint8_t>(100)));
  const std::string message = error_of([&] { read_png8(out_dir() / "huge.png"); });
  EXPECT_NE(message.find("16384x16384"), std::string::npos) << message;
  // Fewer rows of data than the header promises.
  spit(out_dir() / "short.png", handmade_png(4, 4, 8, 0, std::vector<std::uint8_t>(10)));
  EXPECT_THROW(read_png8(out_dir() / "short.png"), FileError);

  spit(out_dir() / "text.png", {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'});
  EXPECT_NE(error_of([&] { read_png8(out_dir() / "text.png"); }).find("not a PNG"),
            std::string::npos);
  EXPECT_THROW(read_png8(out_dir() / "does_not_exist.png"), FileError);
}

TEST(PngImage, RefusesToWriteInvalidImages) {
  const fs::path path = out_dir() / "invalid.png";
  EXPECT_THROW(write_png(path, Image8{}), FileError);
  EXPECT_THROW(write_png(path, Image8{2, 2, 5, std::vector<std::uint8_t>(20)}), FileError);
  EXPECT_THROW(write_png(path, Image8{2, 2, 3, std::vector<std::uint8_t>(11)}), FileError);
  EXPECT_THROW(write_png(path, Image16{kMaxPngSide + 1, 1, 1, {}}), FileError);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_THROW(write_png(out_dir() / "no_dir" / "x.png", random_image8(2, 2, 1, 1)), FileError);
}

}  // namespace ss
