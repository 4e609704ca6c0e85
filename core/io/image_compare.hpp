#pragma once
// Golden-image comparison for snapshot tests.
#include "core/io/png_image.hpp"

#include <cstddef>
#include <filesystem>
#include <string>

namespace ss {

struct ImageDiff {
  bool same_size = false;            // equal width and height
  std::size_t differing_pixels = 0;  // includes pixels covered by only one of the images
  double differing_fraction = 0.0;   // differing_pixels / pixels of the union of both extents
  int max_channel_difference = 0;    // 0-255, over pixels both images cover (255 outside)
  Image8 diff;                       // RGB, the union of both extents
};

// Compares two 8-bit images pixel by pixel, after bringing both to RGBA (grey is replicated,
// a missing alpha is opaque), so images differing only in channel count compare by content.
// A pixel differs when any channel differs by more than `channel_tolerance` (0-255). The diff
// image shows differing pixels in red over a dimmed grey copy of `expected`; pixels outside
// one of the images count as differing.
ImageDiff compare_images(const Image8& actual, const Image8& expected, int channel_tolerance = 8);

// Compares `actual` with the golden PNG. When more than `max_fraction` of the pixels differ, the
// sizes differ, or the golden is missing or unreadable, writes <out_dir>/<name>.actual.png,
// .expected.png (when the golden could be read) and .diff.png (when both exist) and returns a
// message saying what differs and where the files are. Returns an empty string when the images
// agree, after removing files a previous failing run left for `name`.
// With the environment variable SS_UPDATE_GOLDENS set (to anything but "" or "0") a mismatching
// or missing golden is overwritten with `actual` instead, and the result is empty.
std::string check_against_golden(const Image8& actual, const std::filesystem::path& golden,
                                 const std::filesystem::path& out_dir, const std::string& name,
                                 int channel_tolerance = 8, double max_fraction = 0.003);

}  // namespace ss
