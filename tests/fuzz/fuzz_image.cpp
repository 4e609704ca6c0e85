// The image reader every capture goes through: photos (read_rgb_image), masks
// (read_mask_image), and for PNG the 8/16-bit reader of masks and depth frames; for TIFF the
// float reader of variance maps. SS_FUZZ_EXT=png, tiff, jpg or bmp.
#include "core/io/image_file.hpp"
#include "core/io/png_image.hpp"
#include "tests/fuzz/fuzz_input.hpp"

#include <cstring>

namespace {
const std::string kName = std::string("input.") + SS_FUZZ_STRING(SS_FUZZ_EXT);
const bool kPng = std::strcmp(SS_FUZZ_STRING(SS_FUZZ_EXT), "png") == 0;
const bool kTiff = std::strcmp(SS_FUZZ_STRING(SS_FUZZ_EXT), "tiff") == 0;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ss::fuzz::write_input(kName, {data, size});
  ss::fuzz::expect_clean([&] { (void)ss::read_rgb_image(path); });
  ss::fuzz::expect_clean([&] { (void)ss::read_mask_image(path); });
  if (kPng) {
    ss::fuzz::expect_clean([&] { (void)ss::read_png8(path); });
    ss::fuzz::expect_clean([&] { (void)ss::read_png16(path); });
  } else if (kTiff) {
    ss::fuzz::expect_clean([&] { (void)ss::read_float_tiff(path); });
  }
  return 0;
}
