#pragma once
// Damages a PNG as a flipped bit in storage would, yet so that only the inflater notices: one
// byte of the first IDAT chunk's data inverted and the chunk's CRC made right again.
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

namespace ss::test {

// Inverts byte `at` (default: the deflate block header after the zlib header) of the first IDAT.
inline void damage_png_image_data(const std::filesystem::path& png, std::size_t at = 2) {
  std::vector<std::uint8_t> b;
  {
    std::ifstream in(png, std::ios::binary);
    b.assign(std::istreambuf_iterator<char>(in), {});
  }
  for (std::size_t chunk = 8; chunk + 8 <= b.size();) {
    const std::uint32_t n = (std::uint32_t{b[chunk]} << 24) | (std::uint32_t{b[chunk + 1]} << 16) |
                            (std::uint32_t{b[chunk + 2]} << 8) | b[chunk + 3];
    if (std::memcmp(&b[chunk + 4], "IDAT", 4) == 0 && at < n && chunk + 12 + n <= b.size()) {
      b[chunk + 8 + at] ^= 0xff;
      const auto crc =
          static_cast<std::uint32_t>(::crc32(0, &b[chunk + 4], static_cast<uInt>(n + 4)));
      for (int k = 0; k < 4; ++k)
        b[chunk + 8 + n + k] = static_cast<std::uint8_t>(crc >> (24 - 8 * k));
      break;
    }
    chunk += 12 + n;
  }
  std::ofstream(png, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

}  // namespace ss::test
