#pragma once
// JPEG decoding with libjpeg (libjpeg-turbo), so that a damaged photo is one FileError in the
// studio's words: libjpeg's own warnings ("Corrupt JPEG data: ...") and errors never reach
// stderr, and a photo libjpeg had to patch up is not used as if it were whole.
#include "core/io/png_image.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>

namespace ss {

// Decodes the JPEG file `bytes` (named `name` in errors) as stored (no EXIF rotation): grey
// files as one channel, colour ones as three in the order B, G, R (OpenCV's), CMYK converted as
// OpenCV converts it. Pixels go into the buffer `allocate` returns for the layout (8-bit rows
// back to back). Throws FileError (file@offset) when libjpeg fails or warns that the data is
// corrupt, with libjpeg's text in parentheses.
void decode_jpeg(std::span<const std::uint8_t> bytes, const std::filesystem::path& name,
                 const std::function<std::uint8_t*(const PngLayout&)>& allocate);

}  // namespace ss
