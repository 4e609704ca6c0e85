// PNG encodings of write_png: every filter and level reads back as written, and the sliced
// encoder (bands deflated on several threads) gives the same bytes whatever the thread count.
#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/png_image.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <random>

namespace fs = std::filesystem;

namespace ss {
namespace {

Image8 noisy(int w, int h, int channels, unsigned seed) {
  std::mt19937 rng(seed);
  Image8 im{w, h, channels, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * channels)};
  // Smooth ramps with noise, so that every filter has something to predict.
  for (std::size_t i = 0; i < im.pixels.size(); ++i)
    im.pixels[i] = static_cast<std::uint8_t>((i / channels) % w / 3 + (i / channels) / w / 5 +
                                             rng() % 7 + 40 * (i % channels));
  return im;
}

TEST(PngEncoding, EveryEncodingReadsBackAsWritten) {
  const fs::path dir = test::fresh_output_dir("png_encoding", "round_trip");
  using F = PngEncoding::Filter;
  for (int channels = 1; channels <= 4; ++channels)
    for (F filter : {F::Adaptive, F::None, F::Sub, F::Up, F::Paeth})
      for (int threads : {0, 1, 3})
        for (int level : {0, 1, 6}) {
          // 701 x 523 x 3 is about 1.1 MiB of rows: two bands.
          const Image8 im = noisy(701, 523, channels, static_cast<unsigned>(channels + level));
          const fs::path file = dir / "p.png";
          write_png(file, im, {level, filter, level == 1, threads});
          const Image8 back = read_png8(file);
          SCOPED_TRACE(std::to_string(channels) + " channels, filter " +
                       std::to_string(static_cast<int>(filter)) + ", " + std::to_string(threads) +
                       " threads, level " + std::to_string(level));
          EXPECT_EQ(back.channels, channels);
          EXPECT_EQ(back.width, 701);
          EXPECT_EQ(back.height, 523);
          EXPECT_TRUE(back.pixels == im.pixels);
        }
}

TEST(PngEncoding, SlicedBytesDoNotDependOnThreadsAndTinyImagesWork) {
  const fs::path dir = test::fresh_output_dir("png_encoding", "sliced");
  const Image8 im = noisy(1500, 1400, 3, 7);  // 6 MiB: six bands
  std::vector<std::uint8_t> first;
  for (int threads : {1, 2, 5}) {
    write_png(dir / "s.png", im, {1, PngEncoding::Filter::Up, true, threads});
    const auto bytes = read_file_bytes(dir / "s.png");
    if (first.empty()) first = bytes;
    EXPECT_TRUE(bytes == first) << threads << " threads";
  }
  EXPECT_TRUE(read_png8(dir / "s.png").pixels == im.pixels);
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {1, 2000}, {3000, 1}}) {
    const Image8 small = noisy(w, h, 1, 3);
    write_png(dir / "t.png", small, {1, PngEncoding::Filter::Sub, false, 2});
    EXPECT_TRUE(read_png8(dir / "t.png").pixels == small.pixels) << w << "x" << h;
  }
  EXPECT_THROW(write_png(dir / "bad.png", im, {10, PngEncoding::Filter::Up, false, 2}), FileError);
}

}  // namespace
}  // namespace ss
