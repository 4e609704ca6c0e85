#pragma once
// Orientation maps on disk, as Neural Haircut stores them (see docs/capture-folder.md):
//   orientation/NAME.png  8-bit grey, value = bin in degrees (0..179, not rescaled)
//   variance/NAME.tiff    single-channel 32-bit float TIFF, eq. 1 in rad^2
//   preview/NAME.png      RGB visualisation, written only
#include "core/io/png_image.hpp"
#include "core/orientation/orientation_map.hpp"

#include <filesystem>

namespace ss {

// Writes map.bins as an 8-bit grey PNG, atomically. FileError on a map whose arrays disagree with
// its size or holds a bin above 179.
void write_orientation_png(const std::filesystem::path& path, const OrientationMap& map);
// Writes map.variance as a 32-bit float TIFF, atomically. FileError as above.
void write_variance_tiff(const std::filesystem::path& path, const OrientationMap& map);

// The visualisation: hue = the angle over the 180 degrees of a half turn (0 red, 60 green,
// 120 blue), full saturation, brightness = confidence 1/Var^2 normalised robustly: its logarithm
// mapped linearly from the 2nd percentile (dark) to the 98th (full) over the pixels that have an
// orientation; black where variance >= kMaskedVariance (masked or without response). RGB, 8-bit.
// std::invalid_argument for an inconsistent map.
Image8 orientation_preview(const OrientationMap& map);
void write_orientation_preview(const std::filesystem::path& path, const OrientationMap& map);

// Reads an orientation PNG (8-bit grey; FileError naming the file and the first pixel holding a
// value above 179, or for any other channel count) into bins; variance is left empty.
OrientationMap read_orientation_png(const std::filesystem::path& path);
// Reads both files; FileError naming the variance file when its size differs from the PNG's or
// it holds a negative or non-finite value.
OrientationMap read_orientation_map(const std::filesystem::path& orientation_png,
                                    const std::filesystem::path& variance_tiff);

}  // namespace ss
