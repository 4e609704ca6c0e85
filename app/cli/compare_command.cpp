#include "app/cli/compare_command.hpp"

#include "app/cli/image_regression.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/image_file.hpp"
#include "core/io/png_image.hpp"
#include "core/metrics/image_metrics.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>

namespace ss::cli {

namespace {

namespace fs = std::filesystem;

bool is_png(const fs::path& path) {
  std::string e = path.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e == ".png";
}

// PNGs keep their channels; other formats come through OpenCV as RGB.
Image8 read_image(const fs::path& path) {
  if (is_png(path)) return read_png8(path);
  const RgbImage rgb = read_rgb_image(path);
  Image8 im;
  im.width = rgb.width;
  im.height = rgb.height;
  im.channels = 3;
  im.pixels.resize(rgb.pixels.size());
  for (std::size_t i = 0; i < rgb.pixels.size(); ++i)
    im.pixels[i] = static_cast<std::uint8_t>(std::lround(std::clamp(rgb.pixels[i], 0.0f, 255.0f)));
  return im;
}

Image8 read_mask(const fs::path& path) {
  const MaskImage m = read_mask_image(path);
  Image8 im;
  im.width = m.width;
  im.height = m.height;
  im.channels = 1;
  im.pixels = m.pixels;
  return im;
}

std::string db_text(double db) {
  if (std::isinf(db)) return "inf";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4f", db);
  return buf;
}

struct CompareCommand {
  std::string a, b;
  std::optional<std::string> mask, json;
  ImageChannels channels = ImageChannels::PerChannel;
  std::optional<RegressionOptions> check;  // --tolerance: B checked against A as its golden
  std::optional<std::string> diff;
};

// --tolerance turns the exit status into the check's; --diff alone only writes the picture.
void parse_compare_check(const Args& args, CompareCommand& c) {
  c.diff = args.get("diff");
  if (auto t = args.get("tolerance")) {
    c.check = RegressionOptions{c.a, parse_tolerance(*t), c.diff.value_or(""), false};
  }
  if ((c.check || c.diff) && (c.mask || c.channels == ImageChannels::Luminance))
    throw UsageError(
        "--tolerance and --diff check every pixel on R, G, B and alpha; they do not "
        "combine with --mask or --luminance");
}

CompareCommand parse_compare(const Args& args) {
  CompareCommand c;
  if (args.positional().size() != 2) throw UsageError("expected two images, A and B");
  c.a = args.positional()[0];
  c.b = args.positional()[1];
  for (const std::string* f : {&c.a, &c.b})
    if (!is_image_file_name(*f))
      throw UsageError(*f + ": not an image file name (.png .jpg .jpeg .tif .tiff .bmp)");
  c.mask = args.get("mask");
  if (c.mask && !is_image_file_name(*c.mask))
    throw UsageError("--mask: " + *c.mask + " is not an image file name");
  c.json = args.get("json");
  if (args.has("luminance")) c.channels = ImageChannels::Luminance;
  parse_compare_check(args, c);
  return c;
}

nlohmann::json compare_json(const CompareCommand& c, const Image8& ia, const ImageQuality& q,
                            const char* what) {
  nlohmann::json j = {
      {"a", c.a},
      {"b", c.b},
      {"width", ia.width},
      {"height", ia.height},
      {"channels", what},
      {"pixels", q.pixels},
      {"mse", q.mse},
      {"psnr_db", std::isinf(q.psnr_db) ? nlohmann::json("inf") : nlohmann::json(q.psnr_db)},
      {"ssim", q.ssim}};
  if (c.mask) j["mask"] = *c.mask;
  return j;
}

// --tolerance or --diff without it: the verdict line and the diff image.
int check_b_against_a(const CompareCommand& c, const Image8& ia, const Image8& ib) {
  if (c.check) return report_regression(ib, ia, *c.check);
  RegressionOptions picture_only{c.a, kDefaultRegressionTolerance, *c.diff, false};
  report_regression(ib, ia, picture_only);
  return 0;
}

int compare_quality(const CompareCommand& c) {
  const Image8 ia = read_image(c.a);
  const Image8 ib = read_image(c.b);
  Image8 mask;
  if (c.mask) mask = read_mask(*c.mask);
  ImageQuality q;
  try {
    q = compare_image_quality(ia, ib, c.mask ? &mask : nullptr, c.channels);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(c.a + " vs " + c.b + (c.mask ? " (mask " + *c.mask + ")" : "") + ": " +
                             e.what());
  }
  const bool grey = ia.channels <= 2 && ib.channels <= 2;
  const char* what = q.channels == 3 ? "R, G, B" : (grey ? "grey" : "luminance");
  char line[256];
  std::snprintf(line, sizeof(line), "PSNR %s dB\nSSIM %.6f\n", db_text(q.psnr_db).c_str(), q.ssim);
  std::cout << line << "(" << ia.width << "x" << ia.height << ", " << q.pixels
            << " pixels compared on " << what << ")\n";
  if (c.json) write_file_atomic(*c.json, compare_json(c, ia, q, what).dump(2) + "\n");
  return c.check || c.diff ? check_b_against_a(c, ia, ib) : 0;
}

int compare(const CompareCommand& c) {
  if (!c.check) return compare_quality(c);
  return failures_as_check_failed([&] { return compare_quality(c); });
}

}  // namespace

const Subcommand& compare_subcommand() {
  static const Subcommand command = make_subcommand<CompareCommand>(
      "compare", kCompareSummary, kCompareUsage,
      {{"mask", "M", "compare only where the mask (same size, any image format) is above 127"},
       {"luminance", "", "compare luminance (0.2989 R + 0.5870 G + 0.1140 B) instead of R, G, B"},
       {"json", "FILE", "also write the figures as JSON"},
       tolerance_option(),
       diff_option("write the diff image: pixels of B beyond the --tolerance PIXEL in red over "
                   "a dim copy of A")},
      2, parse_compare, compare);
  return command;
}

const std::vector<OptionSpec>& compare_options() {
  return compare_subcommand().options;
}

int run_compare(const std::vector<std::string>& words) {
  return run_subcommand(compare_subcommand(), words);
}

}  // namespace ss::cli
