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

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string one_decimal(double v) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << v;
  return s.str();
}

struct TofSimCommand {
  scan::TofSimOptions options;
  std::filesystem::path out;
};

TofSimCommand parse_tof_sim(const Args& args) {
  TofSimCommand c;
  scan::TofSimOptions& o = c.options;
  const auto dir = args.get("out");
  if (!dir || dir->empty()) throw UsageError("--out DIR is required");
  c.out = *dir;
  if (auto s = args.get("seed")) o.seed = parse_count_in(*s, "seed", 0, UINT64_MAX);
  if (auto s = args.get("views")) o.views = static_cast<int>(parse_count_in(*s, "views", 1, 360));
  if (auto s = args.get("frames"))
    o.frames = static_cast<int>(parse_count_in(*s, "frames", 1, 10000));
  if (auto s = args.get("deformation"))
    o.deformation = static_cast<float>(parse_real_in(*s, "--deformation", 0, 10) / 100);
  if (auto s = args.get("body-bias"))
    o.body_bias_max = static_cast<float>(parse_real_in(*s, "--body-bias", 0, 5) / 100);
  if (auto s = args.get("head-turn"))
    o.head_turn =
        static_cast<float>(parse_real_in(*s, "--head-turn", 0, 20) * std::numbers::pi / 180);
  if (auto s = args.get("style"); s && !synthetic::parse_hair_preset(*s, &o.style))
    throw UsageError("--style: unknown style '" + *s + "' (straight, wavy, curly)");
  return c;
}

int tof_sim(const TofSimCommand& c) {
  // Fail before the simulation, not after it, when the folder cannot be one.
  std::error_code ec;
  if (std::filesystem::exists(c.out, ec) && !std::filesystem::is_directory(c.out, ec))
    throw std::runtime_error(c.out.string() + ": exists and is not a folder");
  const auto start = std::chrono::steady_clock::now();
  const scan::TofCapture capture = scan::simulate_tof_capture(c.options);
  const double simulated = seconds_since(start);
  const auto written_from = std::chrono::steady_clock::now();
  scan::write_tof_capture(capture, c.out);
  const double written = seconds_since(written_from);
  const scan::TofIntrinsics& k = capture.views.front().intrinsics;
  std::cout << "wrote " << c.out.string() << " (" << c.options.views << " views x "
            << c.options.frames << " frames of " << k.width << "x" << k.height << ", "
            << synthetic::hair_preset_name(c.options.style) << ", seed " << c.options.seed
            << "; simulated in " << one_decimal(simulated) << " s, written in "
            << one_decimal(written) << " s)\n";
  return 0;
}

}  // namespace

const Subcommand& tof_sim_subcommand() {
  static const Subcommand command = make_subcommand<TofSimCommand>(
      "tof-sim", kTofSimSummary, kTofSimUsage,
      {{"out", "DIR", "the capture folder to write (created if missing; its frames are replaced)"},
       {"seed", "S", "seed of the head, hairstyle, deformation and noise", "1"},
       {"views", "N", "number of views, the person turning 45 degrees between them, 1..360", "8"},
       {"frames", "N", "frames per view, 1..10000", "100"},
       {"style", "STYLE", "hairstyle: straight (default), wavy or curly"},
       {"deformation", "CM", "largest non-rigid displacement of the body between views, 0..10 cm"},
       {"body-bias", "CM", "largest systematic depth bias on skin, 0..5 cm", "1.2"},
       {"head-turn", "DEG",
        "largest turn of the head against the torso between views, 0..20 degrees"}},
      0, parse_tof_sim, tof_sim);
  return command;
}

const std::vector<OptionSpec>& tof_sim_options() {
  return tof_sim_subcommand().options;
}

int run_tof_sim(const std::vector<std::string>& words) {
  return run_subcommand(tof_sim_subcommand(), words);
}

}  // namespace ss::cli
