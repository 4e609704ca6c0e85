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

// How far a picture may drift from its golden: a pixel differs when one of its channels differs
// by more than `pixel` (0-255), and the pictures agree while at most `area` (a fraction, 0-1) of
// the pixels differ.
struct ImageTolerance {
  int pixel = 8;
  double area = 0.003;
};

struct ImageCheck {
  ImageDiff diff;
  bool passed = false;  // same size and within the tolerance
  // One line with the thresholds and the measured values, e.g. "differs: 0.840 % of pixels
  // beyond 24/255 (550 pixels; allowed 0.100 %), max difference 255"; "matches: ..." when it
  // passed, "differs: size 31x32, expected 32x32" when the sizes differ.
  std::string summary;
};

// compare_images under `tolerance`, with the verdict: the one check behind the golden tests,
// `strand-studio snapshot --compare` and `strand-studio compare --tolerance`.
ImageCheck check_images(const Image8& actual, const Image8& expected,
                        const ImageTolerance& tolerance);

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
