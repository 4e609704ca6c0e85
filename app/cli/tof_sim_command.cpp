#include "app/cli/tof_sim_command.hpp"

#include "core/scan/tof_capture_io.hpp"
#include "core/scan/tof_simulator.hpp"

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace ss::cli {

namespace {

constexpr const char* kPrefix = "strand-studio tof-sim: ";

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string one_decimal(double v) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << v;
  return s.str();
}

}  // namespace

const std::vector<OptionSpec>& tof_sim_options() {
  static const std::vector<OptionSpec> options = {
      {"out", "DIR", "the capture folder to write (created if missing; its frames are replaced)"},
      {"seed", "S", "seed of the head, hairstyle, deformation and noise (default 1)"},
      {"views", "N",
       "number of views, the person turning 45 degrees between them, 1..360 "
       "(default 8)"},
      {"frames", "N", "frames per view, 1..10000 (default 100)"},
      {"style", "STYLE", "hairstyle: straight (default), wavy or curly"},
      {"deformation", "CM", "largest non-rigid displacement of the body between views, 0..10 cm"},
      {"body-bias", "CM", "largest systematic depth bias on skin, 0..5 cm (default 1.2)"},
      {"head-turn", "DEG",
       "largest turn of the head against the torso between views, 0..20 degrees"},
      {"help", "", "show this help"}};
  return options;
}

int run_tof_sim(const std::vector<std::string>& words) {
  scan::TofSimOptions options;
  std::filesystem::path out;
  try {
    const Args args(words, tof_sim_options());
    if (args.has("help")) {
      std::cout << "usage: " << kTofSimUsage << "\n\n"
                << kTofSimSummary << "\n\noptions:\n"
                << options_help(tof_sim_options());
      return 0;
    }
    const auto dir = args.get("out");
    if (!dir || dir->empty()) throw UsageError("--out DIR is required");
    out = *dir;
    if (auto s = args.get("seed")) options.seed = parse_count_in(*s, "seed", 0, UINT64_MAX);
    if (auto s = args.get("views"))
      options.views = static_cast<int>(parse_count_in(*s, "views", 1, 360));
    if (auto s = args.get("frames"))
      options.frames = static_cast<int>(parse_count_in(*s, "frames", 1, 10000));
    if (auto s = args.get("deformation"))
      options.deformation = static_cast<float>(parse_real_in(*s, "--deformation", 0, 10) / 100);
    if (auto s = args.get("body-bias"))
      options.body_bias_max = static_cast<float>(parse_real_in(*s, "--body-bias", 0, 5) / 100);
    if (auto s = args.get("head-turn"))
      options.head_turn =
          static_cast<float>(parse_real_in(*s, "--head-turn", 0, 20) * std::numbers::pi / 180);
    if (auto s = args.get("style"); s && !synthetic::parse_hair_preset(*s, &options.style))
      throw UsageError("--style: unknown style '" + *s + "' (straight, wavy, curly)");
  } catch (const UsageError& e) {
    std::cerr << kPrefix << e.what() << " (see --help)\n";
    return 2;
  }

  try {
    // Fail before the simulation, not after it, when the folder cannot be one.
    std::error_code ec;
    if (std::filesystem::exists(out, ec) && !std::filesystem::is_directory(out, ec))
      throw std::runtime_error(out.string() + ": exists and is not a folder");
    const auto start = std::chrono::steady_clock::now();
    const scan::TofCapture capture = scan::simulate_tof_capture(options);
    const double simulated = seconds_since(start);
    const auto written_from = std::chrono::steady_clock::now();
    scan::write_tof_capture(capture, out);
    const double written = seconds_since(written_from);
    const scan::TofIntrinsics& k = capture.views.front().intrinsics;
    std::cout << "wrote " << out.string() << " (" << options.views << " views x " << options.frames
              << " frames of " << k.width << "x" << k.height << ", "
              << synthetic::hair_preset_name(options.style) << ", seed " << options.seed
              << "; simulated in " << one_decimal(simulated) << " s, written in "
              << one_decimal(written) << " s)\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << kPrefix << e.what() << "\n";
    return 1;
  }
}

}  // namespace ss::cli
