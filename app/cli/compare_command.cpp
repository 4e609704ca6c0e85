#include "app/cli/compare_command.hpp"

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

}  // namespace

const std::vector<OptionSpec>& compare_options() {
  static const std::vector<OptionSpec> options = {
      {"mask", "M", "compare only where the mask (same size, any image format) is above 127"},
      {"luminance", "", "compare luminance (0.2989 R + 0.5870 G + 0.1140 B) instead of R, G, B"},
      {"json", "FILE", "also write the figures as JSON"},
      {"help", "", "show this help"}};
  return options;
}

int run_compare(const std::vector<std::string>& words) {
  std::string a, b;
  std::optional<std::string> mask_path, json_path;
  ImageChannels channels = ImageChannels::PerChannel;
  try {
    const Args args(words, compare_options(), 2);
    if (args.has("help")) {
      std::cout << "usage: " << kCompareUsage << "\n\n"
                << kCompareSummary << "\n\noptions:\n"
                << options_help(compare_options());
      return 0;
    }
    if (args.positional().size() != 2) throw UsageError("expected two images, A and B");
    a = args.positional()[0];
    b = args.positional()[1];
    for (const std::string* f : {&a, &b})
      if (!is_image_file_name(*f))
        throw UsageError(*f + ": not an image file name (.png .jpg .jpeg .tif .tiff .bmp)");
    mask_path = args.get("mask");
    if (mask_path && !is_image_file_name(*mask_path))
      throw UsageError("--mask: " + *mask_path + " is not an image file name");
    json_path = args.get("json");
    if (args.has("luminance")) channels = ImageChannels::Luminance;
  } catch (const UsageError& e) {
    std::cerr << "strand-studio compare: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    const Image8 ia = read_image(a);
    const Image8 ib = read_image(b);
    Image8 mask;
    if (mask_path) mask = read_mask(*mask_path);
    ImageQuality q;
    try {
      q = compare_image_quality(ia, ib, mask_path ? &mask : nullptr, channels);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(a + " vs " + b + (mask_path ? " (mask " + *mask_path + ")" : "") +
                               ": " + e.what());
    }
    const bool grey = ia.channels <= 2 && ib.channels <= 2;
    const char* what = q.channels == 3 ? "R, G, B" : (grey ? "grey" : "luminance");
    char line[256];
    std::snprintf(line, sizeof(line), "PSNR %s dB\nSSIM %.6f\n", db_text(q.psnr_db).c_str(),
                  q.ssim);
    std::cout << line << "(" << ia.width << "x" << ia.height << ", " << q.pixels
              << " pixels compared on " << what << ")\n";
    if (json_path) {
      nlohmann::json j = {
          {"a", a},
          {"b", b},
          {"width", ia.width},
          {"height", ia.height},
          {"channels", what},
          {"pixels", q.pixels},
          {"mse", q.mse},
          {"psnr_db", std::isinf(q.psnr_db) ? nlohmann::json("inf") : nlohmann::json(q.psnr_db)},
          {"ssim", q.ssim}};
      if (mask_path) j["mask"] = *mask_path;
      write_file_atomic(*json_path, j.dump(2) + "\n");
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "strand-studio compare: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace ss::cli
