#include "core/io/image_compare.hpp"

#include "core/io/file_error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <system_error>

namespace ss {

namespace fs = std::filesystem;

namespace {

using Rgba = std::array<int, 4>;

Rgba rgba_at(const Image8& image, int x, int y) {
  const std::uint8_t* p = image.pixels.data() + (static_cast<std::size_t>(y) * image.width + x) *
                                                    static_cast<std::size_t>(image.channels);
  switch (image.channels) {
    case 1:
      return {p[0], p[0], p[0], 255};
    case 2:
      return {p[0], p[0], p[0], p[1]};
    case 3:
      return {p[0], p[1], p[2], 255};
    default:
      return {p[0], p[1], p[2], p[3]};
  }
}

bool usable(const Image8& image) {
  return image.width > 0 && image.height > 0 && image.channels >= 1 && image.channels <= 4 &&
         image.pixels.size() == image.expected_size();
}

bool update_requested() {
  const char* v = std::getenv("SS_UPDATE_GOLDENS");
  return v && *v && std::string(v) != "0";
}

std::string size_text(const Image8& image) {
  return std::to_string(image.width) + "x" + std::to_string(image.height);
}

// Three decimals, so that thresholds such as 0.01 % of a small picture still read apart.
std::string percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3f %%", 100.0 * fraction);
  return text;
}

std::string verdict_text(const ImageDiff& d, const ImageTolerance& t, bool passed) {
  return std::string(passed ? "matches: " : "differs: ") + percent(d.differing_fraction) +
         " of pixels beyond " + std::to_string(t.pixel) + "/255 (" +
         std::to_string(d.differing_pixels) + " pixels; allowed " + percent(t.area) +
         "), max difference " + std::to_string(d.max_channel_difference);
}

}  // namespace

ImageDiff compare_images(const Image8& actual, const Image8& expected, int channel_tolerance) {
  ImageDiff result;
  const bool a_ok = usable(actual), e_ok = usable(expected);
  const int aw = a_ok ? actual.width : 0, ah = a_ok ? actual.height : 0;
  const int ew = e_ok ? expected.width : 0, eh = e_ok ? expected.height : 0;
  result.same_size = aw == ew && ah == eh && a_ok == e_ok;
  const int w = std::max(aw, ew), h = std::max(ah, eh);
  result.diff.width = w;
  result.diff.height = h;
  result.diff.channels = 3;
  result.diff.pixels.assign(static_cast<std::size_t>(w) * h * 3, 0);
  const int tolerance = std::clamp(channel_tolerance, 0, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* out = result.diff.pixels.data() + (static_cast<std::size_t>(y) * w + x) * 3;
      const bool in_a = x < aw && y < ah, in_e = x < ew && y < eh;
      int difference = 255;
      if (in_a && in_e) {
        const Rgba a = rgba_at(actual, x, y), e = rgba_at(expected, x, y);
        difference = 0;
        for (int k = 0; k < 4; ++k) difference = std::max(difference, std::abs(a[k] - e[k]));
      }
      result.max_channel_difference = std::max(result.max_channel_difference, difference);
      if (!(in_a && in_e) || difference > tolerance) {
        ++result.differing_pixels;
        out[0] = 255;
        out[1] = out[2] = 0;
      } else {
        // Rec. 601 luma of the expected pixel over black, at a third of its brightness.
        const Rgba e = rgba_at(expected, x, y);
        const double luma = (0.299 * e[0] + 0.587 * e[1] + 0.114 * e[2]) * e[3] / 255.0;
        out[0] = out[1] = out[2] = static_cast<std::uint8_t>(std::lround(luma / 3.0));
      }
    }
  const std::size_t total = static_cast<std::size_t>(w) * h;
  result.differing_fraction = total ? static_cast<double>(result.differing_pixels) / total : 0.0;
  return result;
}

ImageCheck check_images(const Image8& actual, const Image8& expected,
                        const ImageTolerance& tolerance) {
  ImageCheck check;
  check.diff = compare_images(actual, expected, tolerance.pixel);
  if (!check.diff.same_size) {
    check.summary = "differs: size " + size_text(actual) + ", expected " + size_text(expected);
    return check;
  }
  check.passed = check.diff.differing_fraction <= tolerance.area;
  check.summary = verdict_text(check.diff, tolerance, check.passed);
  return check;
}

std::string check_against_golden(const Image8& actual, const fs::path& golden,
                                 const fs::path& out_dir, const std::string& name,
                                 int channel_tolerance, double max_fraction) {
  const fs::path actual_path = out_dir / (name + ".actual.png");
  const fs::path expected_path = out_dir / (name + ".expected.png");
  const fs::path diff_path = out_dir / (name + ".diff.png");

  std::optional<Image8> expected;
  std::string problem;
  std::error_code ec;
  if (!fs::exists(golden, ec)) {
    problem = "golden image " + golden.string() + " is missing";
  } else {
    try {
      expected = read_png8(golden);
    } catch (const FileError& e) {
      problem = std::string("golden image is unreadable: ") + e.what();
    }
  }

  std::optional<ImageCheck> check;
  if (expected) {
    check = check_images(actual, *expected, {channel_tolerance, max_fraction});
    if (!check->passed) problem = check->summary;
  }

  if (problem.empty()) {
    for (const fs::path& p : {actual_path, expected_path, diff_path}) fs::remove(p, ec);
    return "";
  }
  if (update_requested()) {
    if (golden.has_parent_path()) fs::create_directories(golden.parent_path(), ec);
    write_png(golden, actual);
    for (const fs::path& p : {actual_path, expected_path, diff_path}) fs::remove(p, ec);
    return "";
  }

  fs::create_directories(out_dir, ec);
  std::string written;
  try {
    write_png(actual_path, actual);
    written = actual_path.string();
    if (expected) {
      write_png(expected_path, *expected);
      written += ", " + expected_path.string();
      if (check->diff.diff.width > 0 && check->diff.diff.height > 0) {
        write_png(diff_path, check->diff.diff);
        written += ", " + diff_path.string();
      }
    }
  } catch (const FileError& e) {
    written += (written.empty() ? "" : "; ") + std::string("could not write: ") + e.what();
  }
  return name + ": " + problem + "; wrote " + written;
}

}  // namespace ss
