#include "app/cli/orient_command.hpp"

#include "core/io/file_error.hpp"
#include "core/io/image_file.hpp"
#include "core/io/orientation_map_file.hpp"
#include "core/orientation/orientation_map.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <system_error>

namespace ss::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPrefix = "strand-studio orient: ";

struct Input {
  fs::path image;
  std::string stem;
};

// The single updating line on stderr; silent when stderr is not a terminal.
class ProgressBar {
 public:
  explicit ProgressBar(std::size_t total) : total_(total), live_(::isatty(STDERR_FILENO) == 1) {}
  void show(std::size_t index, const std::string& name, double fraction) {
    if (!live_) return;
    const double overall = (static_cast<double>(index) + std::clamp(fraction, 0.0, 1.0)) /
                           static_cast<double>(std::max<std::size_t>(total_, 1));
    const int percent = static_cast<int>(overall * 100.0);
    if (percent == last_percent_ && name == last_name_) return;
    last_percent_ = percent;
    last_name_ = name;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(overall * kWidth);
    std::string line = "\r[" + std::string(filled, '#') + std::string(kWidth - filled, '.') + "] " +
                       std::to_string(percent) + "% " + std::to_string(index + 1) + "/" +
                       std::to_string(total_) + " " + name;
    if (line.size() > 79) line.resize(79);
    line.resize(80, ' ');
    std::cerr << line << std::flush;
    drawn_ = true;
  }
  // Clears the line so that a message can be printed.
  void clear() {
    if (!live_ || !drawn_) return;
    std::cerr << "\r" << std::string(80, ' ') << "\r" << std::flush;
    drawn_ = false;
    last_percent_ = -1;
  }

 private:
  std::size_t total_;
  bool live_;
  bool drawn_ = false;
  int last_percent_ = -1;
  std::string last_name_;
};

// MASKS/STEM.png, else STEM with another image extension (sorted, so the choice is stable).
std::optional<fs::path> find_mask(const fs::path& masks, const std::string& stem) {
  std::error_code ec;
  const fs::path png = masks / (stem + ".png");
  if (fs::is_regular_file(png, ec)) return png;
  std::vector<fs::path> found;
  for (const auto& entry : fs::directory_iterator(masks, ec)) {
    const fs::path p = entry.path();
    if (p.stem().string() == stem && is_image_file_name(p) && entry.is_regular_file(ec))
      found.push_back(p);
  }
  if (found.empty()) return std::nullopt;
  std::sort(found.begin(), found.end());
  return found.front();
}

bool all_exist(const std::vector<fs::path>& paths) {
  std::error_code ec;
  for (const auto& p : paths)
    if (!fs::is_regular_file(p, ec)) return false;
  return true;
}

}  // namespace

const std::vector<OptionSpec>& orient_options() {
  static const std::vector<OptionSpec> options = {
      {"images", "DIR", "folder of photos (.png .jpg .jpeg .tif .tiff .bmp)"},
      {"image", "FILE", "a single photo instead of --images"},
      {"masks", "DIR", "hair masks: DIR/NAME.png (value > 127 = hair) for the photo NAME.ext"},
      {"out", "DIR",
       "writes DIR/orientation/NAME.png, DIR/variance/NAME.tiff, DIR/preview/NAME.png"},
      {"threads", "N", "worker threads (default 0 = all cores)"},
      {"force", "", "recompute inputs whose three outputs already exist"},
      {"help", "", "show this help"}};
  return options;
}

int run_orient(const std::vector<std::string>& words) {
  std::vector<Input> inputs;
  std::vector<std::string> rejected;  // error lines for files that are not photos
  std::optional<fs::path> masks;
  fs::path out;
  int threads = 0;
  bool force = false;
  try {
    const Args args(words, orient_options());
    if (args.has("help")) {
      std::cout << "usage: " << kOrientUsage << "\n\n"
                << kOrientSummary << "\n\noptions:\n"
                << options_help(orient_options());
      return 0;
    }
    const auto images = args.get("images"), image = args.get("image");
    if (images.has_value() == image.has_value())
      throw UsageError("expected exactly one of --images DIR and --image FILE");
    const auto out_arg = args.get("out");
    if (!out_arg) throw UsageError("--out DIR is required");
    out = *out_arg;
    if (auto t = args.get("threads")) {
      threads = parse_int(*t, "threads");
      if (threads < 0) throw UsageError("--threads: expected 0 (all cores) or more");
    }
    force = args.has("force");
    std::error_code ec;
    if (auto m = args.get("masks")) {
      if (!fs::is_directory(*m, ec)) throw UsageError("--masks: " + *m + " is not a folder");
      masks = *m;
    }
    if (image) {
      inputs.push_back({*image, fs::path(*image).stem().string()});
    } else {
      if (!fs::is_directory(*images, ec))
        throw UsageError("--images: " + *images + " is not a folder");
      std::vector<fs::path> files;
      for (const auto& entry : fs::directory_iterator(*images, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.empty() || name[0] == '.' || entry.is_directory(ec)) continue;
        files.push_back(entry.path());
      }
      if (ec) throw UsageError("--images: cannot list " + *images + ": " + ec.message());
      std::sort(files.begin(), files.end());
      for (const auto& f : files) {
        if (is_image_file_name(f))
          inputs.push_back({f, f.stem().string()});
        else
          rejected.push_back(f.string() +
                             ": not an image file (expected .png, .jpg, .jpeg, .tif, .tiff or "
                             ".bmp)");
      }
    }
  } catch (const UsageError& e) {
    std::cerr << kPrefix << e.what() << " (see --help)\n";
    return 2;
  }

  for (const char* sub : {"orientation", "variance", "preview"}) {
    std::error_code ec;
    fs::create_directories(out / sub, ec);
    if (ec || !fs::is_directory(out / sub)) {
      std::cerr << kPrefix << (out / sub).string() << ": cannot create folder"
                << (ec ? ": " + ec.message() : std::string()) << "\n";
      return 1;
    }
  }

  int failed = 0, written = 0, skipped = 0;
  for (const auto& line : rejected) {
    std::cerr << kPrefix << line << "\n";
    ++failed;
  }
  std::map<std::string, fs::path> seen;
  ProgressBar bar(inputs.size());
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const Input& in = inputs[k];
    const std::string name = in.image.filename().string();
    auto fail = [&](const std::string& message) {
      bar.clear();
      std::cerr << kPrefix << message << "\n";
      ++failed;
    };
    if (auto [it, fresh] = seen.emplace(in.stem, in.image); !fresh) {
      fail(in.image.string() + ": has the same name as " + it->second.string() +
           "; its outputs would overwrite each other's");
      continue;
    }
    const fs::path orientation = out / "orientation" / (in.stem + ".png");
    const fs::path variance = out / "variance" / (in.stem + ".tiff");
    const fs::path preview = out / "preview" / (in.stem + ".png");
    if (!force && all_exist({orientation, variance, preview})) {
      ++skipped;
      continue;
    }
    bar.show(k, name, 0.0);
    try {
      const auto t0 = std::chrono::steady_clock::now();
      const RgbImage image = read_rgb_image(in.image);
      std::optional<MaskImage> mask;
      if (masks) {
        if (auto mask_path = find_mask(*masks, in.stem)) {
          mask = read_mask_image(*mask_path);
          if (mask->width != image.width || mask->height != image.height)
            throw FileError(*mask_path, "mask is " + std::to_string(mask->width) + "x" +
                                            std::to_string(mask->height) + ", but the image " +
                                            in.image.string() + " is " +
                                            std::to_string(image.width) + "x" +
                                            std::to_string(image.height));
        } else {
          bar.clear();
          std::cerr << kPrefix << in.image.string() << ": no mask " << in.stem << ".png in "
                    << masks->string() << ", computing every pixel\n";
        }
      }
      OrientationOptions options;
      options.threads = threads;
      options.mask = mask ? &*mask : nullptr;
      options.progress = [&](double f) {
        bar.show(k, name, f);
        return true;
      };
      const OrientationMap map = compute_orientation_map(image, options);
      write_variance_tiff(variance, map);
      write_orientation_preview(preview, map);
      write_orientation_png(orientation, map);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      bar.clear();
      char timing[32];
      std::snprintf(timing, sizeof(timing), "%.2f s", seconds);
      std::cout << in.image.string() << ": wrote " << orientation.string() << ", "
                << variance.string() << ", " << preview.string() << " (" << image.width << "x"
                << image.height << (mask ? ", masked" : "") << ", " << timing << ")\n"
                << std::flush;
      ++written;
    } catch (const std::exception& e) {
      fail(e.what());
    }
  }
  bar.clear();
  std::cout << "orient: " << written << " written, " << skipped << " skipped (outputs exist), "
            << failed << " failed\n";
  return failed > 0 ? 1 : 0;
}

}  // namespace ss::cli
