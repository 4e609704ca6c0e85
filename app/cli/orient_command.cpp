#include "app/cli/orient_command.hpp"

#include "core/io/file_error.hpp"
#include "core/io/image_file.hpp"
#include "core/io/orientation_map_file.hpp"
#include "core/orientation/orientation_job.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <mutex>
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

struct OrientCommand {
  std::vector<Input> inputs;
  std::vector<std::string> rejected;  // error lines for files that are not photos
  std::optional<fs::path> masks;
  fs::path out;
  OrientationJobOptions job;
  bool force = false;
  bool preview = true;
};

// The photos of a folder, sorted; other files are rejected with a line each.
void list_folder(const std::string& folder, OrientCommand& c) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw UsageError("--images: " + folder + " is not a folder");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name[0] == '.' || entry.is_directory(ec)) continue;
    files.push_back(entry.path());
  }
  if (ec) throw UsageError("--images: cannot list " + folder + ": " + ec.message());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    if (is_image_file_name(f))
      c.inputs.push_back({f, f.stem().string()});
    else
      c.rejected.push_back(f.string() +
                           ": not an image file (expected .png, .jpg, .jpeg, .tif, .tiff or .bmp)");
  }
}

OrientCommand parse_orient(const Args& args) {
  OrientCommand c;
  const auto images = args.get("images"), image = args.get("image");
  if (images.has_value() == image.has_value())
    throw UsageError("expected exactly one of --images DIR and --image FILE");
  const auto out = args.get("out");
  if (!out) throw UsageError("--out DIR is required");
  c.out = *out;
  if (auto t = args.get("threads")) {
    c.job.threads = parse_int(*t, "threads");
    if (c.job.threads < 0) throw UsageError("--threads: expected 0 (all cores) or more");
  }
  c.force = args.has("force");
  c.preview = !args.has("no-preview");
  std::error_code ec;
  if (auto m = args.get("masks")) {
    if (!fs::is_directory(*m, ec)) throw UsageError("--masks: " + *m + " is not a folder");
    c.masks = *m;
  }
  if (image)
    c.inputs.push_back({*image, fs::path(*image).stem().string()});
  else
    list_folder(*images, c);
  return c;
}

bool make_output_folders(const fs::path& out, bool preview) {
  for (const char* sub : {"orientation", "variance", "preview"}) {
    if (!preview && std::string(sub) == "preview") continue;
    std::error_code ec;
    fs::create_directories(out / sub, ec);
    if (ec || !fs::is_directory(out / sub)) {
      std::cerr << kPrefix << (out / sub).string() << ": cannot create folder"
                << (ec ? ": " + ec.message() : std::string()) << "\n";
      return false;
    }
  }
  return true;
}

// The outputs of the photo `stem`; no preview path with --no-preview.
OrientationOutputs outputs_of(const OrientCommand& c, const std::string& stem) {
  return {c.out / "orientation" / (stem + ".png"), c.out / "variance" / (stem + ".tiff"),
          c.preview ? c.out / "preview" / (stem + ".png") : fs::path()};
}

std::vector<fs::path> paths_of(const OrientationOutputs& o) {
  std::vector<fs::path> paths;
  for (const fs::path* p : {&o.orientation_png, &o.variance_tiff, &o.preview_png})
    if (!p->empty()) paths.push_back(*p);
  return paths;
}

struct Tally {
  int failed = 0, written = 0, skipped = 0;
};

// The photos to compute, with their outputs: inputs whose name another input has already taken
// fail, inputs whose outputs (three, two with --no-preview) exist are skipped unless --force.
std::vector<OrientationPhoto> plan(const OrientCommand& c, Tally& tally) {
  std::vector<OrientationPhoto> todo;
  std::map<std::string, fs::path> seen;
  for (const Input& in : c.inputs) {
    if (auto [it, fresh] = seen.emplace(in.stem, in.image); !fresh) {
      std::cerr << kPrefix << in.image.string() << ": has the same name as " << it->second.string()
                << "; its outputs would overwrite each other's\n";
      ++tally.failed;
      continue;
    }
    OrientationPhoto photo;
    photo.image = in.image;
    photo.outputs = outputs_of(c, in.stem);
    if (!c.force && all_exist(paths_of(photo.outputs))) {
      ++tally.skipped;
      continue;
    }
    if (c.masks)
      if (auto mask = find_mask(*c.masks, in.stem)) photo.mask_file = *mask;
    todo.push_back(std::move(photo));
  }
  return todo;
}

void report_written(const OrientationPhoto& photo, const OrientationPhotoResult& r) {
  char timing[32];
  std::snprintf(timing, sizeof(timing), "%.2f s", r.seconds);
  std::cout << photo.image.string() << ": wrote ";
  const std::vector<fs::path> paths = paths_of(photo.outputs);
  for (std::size_t i = 0; i < paths.size(); ++i) std::cout << (i ? ", " : "") << paths[i].string();
  std::cout << " (" << r.map.width << "x" << r.map.height << (r.masked ? ", masked" : "") << ", "
            << timing << ")\n"
            << std::flush;
}

int orient(const OrientCommand& c) {
  if (!make_output_folders(c.out, c.preview)) return 1;
  Tally tally;
  for (const auto& line : c.rejected) {
    std::cerr << kPrefix << line << "\n";
    ++tally.failed;
  }
  const std::vector<OrientationPhoto> photos = plan(c, tally);
  ProgressBar bar(photos.size());
  // Progress comes from the computing thread, finished photos from the writing one.
  std::mutex console;
  OrientationJobEvents events;
  events.on_progress = [&](std::size_t k, double f) {
    std::lock_guard lock(console);
    bar.show(k, photos[k].image.filename().string(), f);
  };
  events.on_photo = [&](std::size_t k, const OrientationPhotoResult& r) {
    std::lock_guard lock(console);
    bar.clear();
    // Said only of photos that could be read: a bad photo gets its one error line.
    if (c.masks && !r.masked && !r.map.bins.empty())
      std::cerr << kPrefix << photos[k].image.string() << ": no mask "
                << photos[k].image.stem().string() << ".png in " << c.masks->string()
                << ", computed every pixel\n";
    if (!r.error.empty()) {
      std::cerr << kPrefix << r.error << "\n";
      ++tally.failed;
      return;
    }
    report_written(photos[k], r);
    ++tally.written;
  };
  OrientationJobOptions job = c.job;
  job.keep_maps = false;  // written, then freed: a long batch holds only the photos in flight
  run_orientation_job(photos, job, nullptr, events);
  bar.clear();
  std::cout << "orient: " << tally.written << " written, " << tally.skipped
            << " skipped (outputs exist), " << tally.failed << " failed\n";
  return tally.failed > 0 ? 1 : 0;
}

}  // namespace

const Subcommand& orient_subcommand() {
  static const Subcommand command = make_subcommand<OrientCommand>(
      "orient", kOrientSummary, kOrientUsage,
      {
          {"images", "DIR", "folder of photos (.png .jpg .jpeg .tif .tiff .bmp)"},
          {"image", "FILE", "a single photo instead of --images"},
          {"masks", "DIR", "hair masks: DIR/NAME.png (value > 127 = hair) for the photo NAME.ext"},
          {"out", "DIR",
           "writes DIR/orientation/NAME.png, DIR/variance/NAME.tiff, DIR/preview/NAME.png"},
          {"threads", "N", "worker threads", "0 = all cores"},
          {"force", "", "recompute inputs whose outputs already exist"},
          {"no-preview", "", "do not write DIR/preview/NAME.png (nor need it to skip an input)"},
      },
      0, parse_orient, orient);
  return command;
}

const std::vector<OptionSpec>& orient_options() {
  return orient_subcommand().options;
}

int run_orient(const std::vector<std::string>& words) {
  return run_subcommand(orient_subcommand(), words);
}

}  // namespace ss::cli
