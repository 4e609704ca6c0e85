#include "app/cli/synth_capture_command.hpp"

#include "core/synthetic/synth_capture.hpp"

#include <unistd.h>

#include <cstdio>
#include <functional>
#include <iostream>
#include <sstream>

namespace ss::cli {

namespace {

constexpr const char* kPrefix = "strand-studio synth-capture: ";

synthetic::SynthCaptureOptions parse_synth_capture(const Args& args) {
  synthetic::SynthCaptureOptions options;
  const auto out = args.get("out");
  if (!out || out->empty()) throw UsageError("--out DIR is required");
  options.out = *out;
  if (auto v = args.get("views")) {
    options.views = parse_int(*v, "views");
    if (options.views < 1 || options.views > 10000)
      throw UsageError("--views: " + *v + " is outside 1..10000");
  }
  if (auto s = args.get("size")) {
    std::tie(options.width, options.height) = parse_size(*s, "size");
    if (options.width < 1 || options.height < 1 || options.width > 16384 || options.height > 16384)
      throw UsageError("--size: " + *s + " is outside 1x1..16384x16384");
  }
  if (auto s = args.get("style"); s && !synthetic::parse_hair_preset(*s, &options.style))
    throw UsageError("--style: unknown style '" + *s + "' (straight, wavy, curly)");
  if (auto s = args.get("seed")) options.seed = parse_count_in(*s, "seed", 0, UINT64_MAX);
  if (auto s = args.get("strands")) {
    const std::uint64_t n = parse_count_in(*s, "strands", 0, UINT64_MAX);
    if (n < 1 || n > 10'000'000) throw UsageError("--strands: " + *s + " is outside 1..10000000");
    options.strands = static_cast<std::size_t>(n);
  }
  if (auto s = args.get("units")) {
    if (*s != "m" && *s != "cm" && *s != "mm")
      throw UsageError("--units: expected m, cm or mm, not '" + *s + "'");
    options.units = *s;
  }
  if (auto s = args.get("up")) {
    if (*s != "y" && *s != "z") throw UsageError("--up: expected y or z, not '" + *s + "'");
    options.up = (*s)[0];
  }
  options.person_masks = args.has("person-masks");
  return options;
}

// A line updated in place on a terminal, else a line per tenth done.
std::function<void(double, const std::string&)> printed_progress(bool live) {
  return [live, last_tenth = -1](double fraction, const std::string& status) mutable {
    if (live) {
      char line[96];
      std::snprintf(line, sizeof line, "\r[%3d%%] %-60.60s", static_cast<int>(fraction * 100),
                    status.c_str());
      std::cerr << line << std::flush;
      return;
    }
    const int tenth = static_cast<int>(fraction * 10);
    if (tenth == last_tenth) return;
    last_tenth = tenth;
    std::cerr << kPrefix << static_cast<int>(fraction * 100) << "% " << status << "\n";
  };
}

int synth_capture(const synthetic::SynthCaptureOptions& parsed) {
  synthetic::SynthCaptureOptions options = parsed;
  const bool live = ::isatty(STDERR_FILENO) == 1;
  options.on_progress = printed_progress(live);
  synthetic::SynthCaptureResult result;
  try {
    result = synthetic::write_synthetic_capture(options);
  } catch (const std::exception&) {
    if (live) std::cerr << "\n";
    throw;
  }
  if (live) std::cerr << "\r" << std::string(70, ' ') << "\r" << std::flush;
  std::ostringstream seconds;
  seconds.precision(1);
  seconds << std::fixed << result.seconds;
  std::cout << "wrote " << options.out.string() << " (" << result.views_written << " views of "
            << options.width << "x" << options.height << ", "
            << synthetic::hair_preset_name(options.style) << ", seed " << options.seed << ", "
            << result.strands << " strands) in " << seconds.str() << " s\n";
  return 0;
}

}  // namespace

const Subcommand& synth_capture_subcommand() {
  static const Subcommand command = make_subcommand<synthetic::SynthCaptureOptions>(
      "synth-capture", kSynthCaptureSummary, kSynthCaptureUsage,
      {{"out", "DIR", "the capture folder to write (created if missing; its files are replaced)"},
       {"views", "N", "number of cameras, 1..10000", "32"},
       {"size", "WxH", "image size in pixels", "1024x1024"},
       {"style", "STYLE", "hairstyle: straight (default), wavy or curly"},
       {"seed", "S", "seed of the head, hairstyle and shading", "1"},
       {"strands", "N", "number of strands (default: the style's 10000)"},
       {"units", "U", "units of the folder's cameras, strands and head: m, cm or mm", "m"},
       {"up", "AXIS", "up axis of the folder: y or z", "y"},
       {"person-masks", "", "body masks of the whole person, hair included"}},
      0, parse_synth_capture, synth_capture);
  return command;
}

const std::vector<OptionSpec>& synth_capture_options() {
  return synth_capture_subcommand().options;
}

int run_synth_capture(const std::vector<std::string>& words) {
  return run_subcommand(synth_capture_subcommand(), words);
}

}  // namespace ss::cli
