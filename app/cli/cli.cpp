#include "app/cli/cli.hpp"

#include <functional>
#include <iostream>
#include <sstream>
#include <system_error>

#include "app/cli/args.hpp"
#include "app/cli/compare_command.hpp"
#include "app/cli/convert_command.hpp"
#include "app/cli/fit_command.hpp"
#include "app/cli/groom_command.hpp"
#include "app/cli/orient_command.hpp"
#include "app/cli/scan_command.hpp"
#include "app/cli/simulate_command.hpp"
#include "app/cli/synth_capture_command.hpp"
#include "app/cli/tof_sim_command.hpp"
#include "app/cli/train_dynamics_command.hpp"
#include "app/headless.hpp"
#include "app/window.hpp"
#include "app/workspace_registry.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/png_image.hpp"
#include "core/io/strand_file.hpp"
#include "core/metrics/strand_metrics.hpp"
#include "core/synthetic/hairstyle.hpp"

namespace ss::cli {

namespace {

struct Subcommand {
  std::string name, summary, usage;
  std::vector<OptionSpec> options;
  std::function<int(const Args&)> run;
  std::size_t max_positional = 0;
  // Commands that parse their own words (and print their own help and errors).
  std::function<int(const std::vector<std::string>&)> run_words = {};
};

const std::vector<OptionSpec> kStudioOptions = {
    {"demo", "STYLE", "open the demo scene: straight, wavy (default) or curly"},
    {"project", "FILE", "open a project (.ssproj)"},
    {"capture", "DIR",
     "open a capture folder (images/, masks/, sparse/0/; docs/capture-folder.md)"},
    {"workspace", "NAME", "start in capture, scan, groom, fit or animate"},
    {"size", "WxH", "window size in pixels"},
    {"screenshot", "FILE",
     "write the window's pixels to FILE.png after --frames frames, then quit"},
    {"frames", "N", "frames to draw before --screenshot (default 3)"},
    {"isolated", "", "ignore saved settings and disable autosave"},
    {"demo-out", "DIR",
     "where the headless demo writes when no display exists (default ./strand-studio-demo)"},
    {"help", "", "show this help"}};

const std::vector<OptionSpec> kSnapshotOptions = {
    {"project", "FILE", "render this project (.ssproj)"},
    {"demo", "STYLE", "render the demo scene: straight, wavy or curly"},
    {"capture", "DIR", "render a capture folder (docs/capture-folder.md)"},
    {"scan", "DIR", "scan a time-of-flight capture (docs/scan-format.md) and show the result"},
    {"scan-iterations", "N", "with --scan: refinement iterations (default 7)"},
    {"workspace", "NAME", "capture, scan, groom, fit or animate (default groom; scan with --scan)"},
    {"camera", "N", "look through camera N of the scene's camera rig"},
    {"image-view", "", "capture workspace: show camera N's picture instead of the 3D view"},
    {"layers", "LIST",
     "picture layers, comma-separated: photo, mask, orientation, variance, strands, silhouette, "
     "error (default photo)"},
    {"compute-maps", "", "compute orientation maps first (capture workspace)"},
    {"fibres", "", "grow fibres from the guides first (groom workspace)"},
    {"frame", "N", "animate workspace: bake the hair under --track and show frame N"},
    {"track", "T", "with --frame: nod, shake (default), turn, walk, or a JSON/CSV/glTF pose track"},
    {"trails", "", "with --frame: trail the tips of 12 guides spread over the scalp"},
    {"strands", "STYLE", "draw strands as lines, ribbons, points or gaussians"},
    {"fit-iteration", "N",
     "fit workspace with --capture: fit for 2N iterations, snapshot while paused after N"},
    {"fit-strands", "K", "with --fit-iteration: strands fitted (default 1000)"},
    {"no-mip", "", "gaussians without the 2D Mip filter (to see the aliasing it removes)"},
    {"orbit", "AZ,EL,DIST", "orbit view: azimuth and elevation in degrees, distance in metres"},
    {"size", "WxH", "image size in pixels (default 1280x720)"},
    {"no-ui", "", "render the viewport alone, without the studio's panels"},
    {"out", "FILE.png", "output image"},
    {"help", "", "show this help"}};

const std::vector<OptionSpec> kDemoOptions = {
    {"out", "DIR", "output folder (default ./strand-studio-demo)"},
    {"style", "STYLE", "straight, wavy (default) or curly"},
    {"size", "WxH", "snapshot size (default 1280x720)"},
    {"help", "", "show this help"}};

Workspace workspace_option(const Args& args) {
  Workspace w = Workspace::Groom;
  if (auto name = args.get("workspace"); name && !parse_workspace(*name, &w))
    throw UsageError("--workspace: unknown workspace '" + *name + "' (" + workspace_key_list() +
                     ")");
  return w;
}

// Fails early, before any rendering, when the output cannot be written.
void check_output_path(const std::filesystem::path& out) {
  std::error_code ec;
  const auto dir = out.has_parent_path() ? out.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(dir, ec))
    throw std::runtime_error(out.string() + ": folder " + dir.string() + " does not exist");
  if (std::filesystem::is_directory(out, ec))
    throw std::runtime_error(out.string() + ": is a folder");
}

const std::vector<OptionSpec> kMetricsOptions = {
    {"pred", "FILE", "predicted strands (.hair .data .bin .ply .obj), read as stored"},
    {"gt", "FILE", "ground-truth strands, read as stored (metres), resampled to 100 points"},
    {"scale", "S", "multiply the prediction by S to bring it to the ground truth's units"},
    {"json", "FILE", "also write the table as JSON (percent), keys 2/20, 3/30, 4/40"},
    {"help", "", "show this help"}};

int run_metrics(const Args& args) {
  const auto pred_path = args.get("pred"), gt_path = args.get("gt");
  if (!pred_path || !gt_path) throw UsageError("--pred FILE and --gt FILE are required");
  MetricOptions options;
  if (auto s = args.get("scale")) {
    const auto v = parse_floats(*s, 1, "scale");
    if (v[0] <= 0) throw UsageError("--scale: must be positive");
    options.scale = v[0];
  }
  if (auto j = args.get("json")) check_output_path(*j);
  // Both files are taken as stored: no unit or axis guessing, so the comparison is exactly what
  // the files say (plus --scale on the prediction).
  StrandImportOptions as_stored;
  as_stored.scale = 1.f;
  as_stored.up = 'y';
  const StrandSetData pred = read_strands(*pred_path, as_stored);
  const StrandSetData gt = read_strands(*gt_path, as_stored);
  const auto scores = strand_prf(pred, gt, kDefaultMetricThresholds, options);
  std::printf("%-10s %10s %10s %10s\n", "threshold", "precision", "recall", "F-score");
  for (std::size_t i = 0; i < scores.size(); ++i) {
    const MetricThreshold& t = kDefaultMetricThresholds[i];
    char name[32];
    std::snprintf(name, sizeof(name), "%g mm/%g°", t.radius_m * 1e3, t.angle_deg);
    std::printf("%-11s %9.2f%% %9.2f%% %9.2f%%\n", name, 100 * scores[i].precision,
                100 * scores[i].recall, 100 * scores[i].f);
  }
  if (auto j = args.get("json")) {
    write_file_atomic(*j, prf_table_json(scores).dump(2) + "\n");
    std::cout << "wrote " << *j << "\n";
  }
  return 0;
}

int run_snapshot(const Args& args) {
  SnapshotRequest request;
  const int sources =
      args.has("project") + args.has("demo") + args.has("capture") + args.has("scan");
  if (sources != 1)
    throw UsageError(
        "give exactly one of --project FILE, --demo STYLE, --capture DIR or --scan DIR");
  if (auto s = args.get("scan")) request.scan = *s;
  if (auto p = args.get("project")) request.project = *p;
  if (auto d = args.get("demo")) request.demo = *d;
  if (auto c = args.get("capture")) request.capture = *c;
  request.image_view = args.has("image-view");
  request.compute_maps = args.has("compute-maps");
  request.fibres = args.has("fibres");
  if (auto list = args.get("layers")) {
    if (!request.image_view) throw UsageError("--layers needs --image-view");
    CaptureLayerToggles& t = request.layers;
    t = {};
    t.photo = false;
    std::stringstream words(*list);
    for (std::string word; std::getline(words, word, ',');) {
      bool* flag = word == "photo"         ? &t.photo
                   : word == "mask"        ? &t.hair_mask
                   : word == "orientation" ? &t.orientation
                   : word == "variance"    ? &t.variance
                   : word == "strands"     ? &t.strands
                   : word == "silhouette"  ? &t.silhouette
                   : word == "error"       ? &t.error
                                           : nullptr;
      if (!flag) throw UsageError("--layers: unknown layer '" + word + "'");
      *flag = true;
    }
  }
  if (request.image_view && request.camera < 0 && !args.has("camera")) request.camera = 0;
  request.workspace = workspace_option(args);
  if (!request.scan.empty() && !args.has("workspace")) request.workspace = Workspace::Scan;
  if (auto n = args.get("scan-iterations")) {
    if (request.scan.empty()) throw UsageError("--scan-iterations needs --scan DIR");
    request.scan_iterations = static_cast<int>(parse_count_in(*n, "--scan-iterations", 0, 50));
  }
  if (args.has("camera") && args.has("orbit"))
    throw UsageError("give --camera or --orbit, not both");
  if (auto c = args.get("camera")) {
    request.camera = parse_int(*c, "camera");
    if (request.camera < 0) throw UsageError("--camera: must be 0 or more");
  }
  if (auto o = args.get("orbit")) {
    const auto v = parse_floats(*o, 3, "orbit");
    if (v[2] <= 0) throw UsageError("--orbit: the distance must be positive");
    request.orbit = Eigen::Vector3f(v[0], v[1], v[2]);
  }
  if (auto s = args.get("size")) std::tie(request.width, request.height) = parse_size(*s, "size");
  request.ui = !args.has("no-ui");
  if (auto style = args.get("strands")) {
    StrandStyle st;
    if (!parse_strand_style(*style, &st))
      throw UsageError("--strands: unknown style '" + *style +
                       "' (lines, ribbons, points, gaussians)");
    request.strand_style = st;
  }
  request.mip_filter = !args.has("no-mip");
  if (auto n = args.get("fit-iteration")) {
    if (request.workspace != Workspace::Fit || request.capture.empty())
      throw UsageError("--fit-iteration needs --workspace fit and --capture DIR");
    const int it = parse_int(*n, "fit-iteration");
    if (it < 1 || it > 100000) throw UsageError("--fit-iteration: must be in [1, 100000]");
    request.fit_iteration = it;
    if (auto k = args.get("fit-strands")) {
      const int strands = parse_int(*k, "fit-strands");
      if (strands < 1 || strands > 1000000)
        throw UsageError("--fit-strands: must be in [1, 1000000]");
      request.fit_strands = static_cast<std::size_t>(strands);
    }
  } else if (args.has("fit-strands")) {
    throw UsageError("--fit-strands needs --fit-iteration N");
  }
  if (auto f = args.get("frame")) {
    if (request.workspace != Workspace::Animate)
      throw UsageError("--frame needs --workspace animate");
    const int frame = parse_int(*f, "frame");
    if (frame < 0 || frame > 100000) throw UsageError("--frame: must be in [0, 100000]");
    request.animate_frame = frame;
    if (auto t = args.get("track")) request.track = *t;
    request.trails = args.has("trails");
  } else if (args.has("track") || args.has("trails")) {
    throw UsageError("--track and --trails need --frame N");
  }
  const auto out = args.get("out");
  if (!out) throw UsageError("--out FILE.png is required");
  check_output_path(*out);
  SnapshotTimings t;
  const Image8 image = render_snapshot(request, &t);
  write_png(*out, image);
  std::cout << "wrote " << *out << " (" << request.width << "x" << request.height << ", "
            << static_cast<int>(t.total_ms) << " ms)\n";
  return 0;
}

int run_demo(const Args& args) {
  int width = 1280, height = 720;
  if (auto s = args.get("size")) std::tie(width, height) = parse_size(*s, "size");
  const std::string style = args.get("style").value_or("wavy");
  return run_headless_demo(args.get("out").value_or("strand-studio-demo"), style, width, height);
}

int run_studio(const Args& args) {
  WindowOptions options;
  if (args.has("project") + args.has("demo") + args.has("capture") > 1)
    throw UsageError("give one of --project, --demo or --capture");
  if (auto p = args.get("project")) options.project = *p;
  if (auto c = args.get("capture")) options.capture = *c;
  if (auto d = args.get("demo")) options.demo = *d;
  synthetic::HairPreset preset;
  if (!synthetic::parse_hair_preset(options.demo, &preset))
    throw UsageError("--demo: unknown style '" + options.demo + "' (straight, wavy, curly)");
  if (args.has("workspace")) options.workspace = workspace_option(args);
  if (auto s = args.get("size")) std::tie(options.width, options.height) = parse_size(*s, "size");
  if (auto f = args.get("screenshot")) {
    check_output_path(*f);
    options.screenshot = *f;
  }
  if (auto n = args.get("frames")) options.frames = std::max(1, parse_int(*n, "frames"));
  options.isolated = args.has("isolated") || !options.screenshot.empty();
  const int code = run_window(options);
  if (code != kNoDisplay) return code;
  if (!options.screenshot.empty()) {
    std::cerr << "strand-studio: no display available, so no window to take --screenshot of\n";
    return 1;
  }
  std::cerr << "strand-studio: no display available ($DISPLAY is unset or cannot be opened); "
               "running the headless demo instead\n";
  return run_headless_demo(args.get("demo-out").value_or("strand-studio-demo"), options.demo, 1280,
                           720);
}

std::vector<Subcommand> subcommands() {
  return {
      {"studio", "open the studio window (the default subcommand)",
       "strand-studio [studio] [--demo STYLE | --project FILE] [--workspace NAME]", kStudioOptions,
       run_studio},
      {"snapshot", "render what the studio shows to a PNG, headless (OSMesa)",
       "strand-studio snapshot (--project P | --demo STYLE | --capture DIR | --scan DIR) "
       "--workspace NAME (--camera N | --orbit AZ,EL,DIST) --size WxH [--no-ui] --out FILE.png",
       kSnapshotOptions, run_snapshot},
      {"demo", "write snapshots of every workspace of the demo and a timing report, headless",
       "strand-studio demo [--out DIR] [--style STYLE] [--size WxH]", kDemoOptions, run_demo},
      {"convert", kConvertSummary, kConvertUsage, convert_options(), {}, 2, run_convert},
      {"orient", kOrientSummary, kOrientUsage, orient_options(), {}, 0, run_orient},
      {"synth-capture",
       kSynthCaptureSummary,
       kSynthCaptureUsage,
       synth_capture_options(),
       {},
       0,
       run_synth_capture},
      {"tof-sim", kTofSimSummary, kTofSimUsage, tof_sim_options(), {}, 0, run_tof_sim},
      {"scan", kScanSummary, kScanUsage, scan_options(), {}, 0, run_scan},
      {"groom", kGroomSummary, kGroomUsage, groom_options(), {}, 0, run_groom},
      {"simulate", kSimulateSummary, kSimulateUsage, simulate_options(), {}, 0, run_simulate},
      {"train-dynamics",
       kTrainDynamicsSummary,
       kTrainDynamicsUsage,
       train_dynamics_options(),
       {},
       0,
       run_train_dynamics},
      {"compare", kCompareSummary, kCompareUsage, compare_options(), {}, 2, run_compare},
      {"fit", kFitSummary, kFitUsage, fit_options(), {}, 0, run_fit},
      {"metrics", "precision, recall and F-score of strands against a ground truth",
       "strand-studio metrics --pred A --gt B [--scale S] [--json FILE]", kMetricsOptions,
       run_metrics},
  };
}

void print_main_help() {
  std::cout << "Strand Studio " << SS_VERSION
            << ": capture, groom, fit and animate hair.\n\n"
               "usage: strand-studio [SUBCOMMAND] [OPTIONS]\n\nsubcommands:\n";
  for (const auto& s : subcommands()) {
    std::string name = "  " + s.name;
    name.resize(16, ' ');
    std::cout << name << s.summary << "\n";
  }
  std::cout << "\n`strand-studio SUBCOMMAND --help` describes each one.\n";
}

}  // namespace

int run(const std::vector<std::string>& args) {
  std::vector<std::string> rest = args;
  std::string name = "studio";
  if (!rest.empty() && (rest[0] == "--help" || rest[0] == "-h" || rest[0] == "help")) {
    print_main_help();
    return 0;
  }
  if (!rest.empty() && rest[0] == "--version") {
    std::cout << "strand-studio " << SS_VERSION << "\n";
    return 0;
  }
  if (!rest.empty() && rest[0].rfind("--", 0) != 0) {
    name = rest[0];
    rest.erase(rest.begin());
  }
  for (const auto& s : subcommands()) {
    if (s.name != name) continue;
    if (s.run_words) return s.run_words(rest);
    try {
      const Args parsed(rest, s.options, s.max_positional);
      if (parsed.has("help")) {
        std::cout << "usage: " << s.usage << "\n\n"
                  << s.summary << "\n\noptions:\n"
                  << options_help(s.options);
        return 0;
      }
      return s.run(parsed);
    } catch (const UsageError& e) {
      std::cerr << "strand-studio " << name << ": " << e.what() << " (see --help)\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "strand-studio " << name << ": " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "strand-studio: unknown subcommand '" << name << "' (see --help)\n";
  return 2;
}

}  // namespace ss::cli
