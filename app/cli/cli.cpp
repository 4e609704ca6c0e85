#include "app/cli/cli.hpp"

#include <algorithm>
#include <iostream>
#include <sstream>
#include <system_error>

#include <tbb/parallel_invoke.h>

#include "app/cli/compare_command.hpp"
#include "app/cli/convert_command.hpp"
#include "app/cli/export_command.hpp"
#include "app/cli/fit_command.hpp"
#include "app/cli/groom_command.hpp"
#include "app/cli/head_command.hpp"
#include "app/cli/image_regression.hpp"
#include "app/cli/orient_command.hpp"
#include "app/cli/scan_command.hpp"
#include "app/cli/simulate_command.hpp"
#include "app/cli/subcommand.hpp"
#include "app/cli/synth_capture_command.hpp"
#include "app/cli/tof_sim_command.hpp"
#include "app/cli/train_dynamics_command.hpp"
#include "app/headless.hpp"
#include "app/window.hpp"
#include "app/workspace_registry.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/file_formats.hpp"
#include "core/io/png_image.hpp"
#include "core/io/scene_import.hpp"
#include "core/io/strand_file.hpp"
#include "core/metrics/strand_metrics.hpp"
#include "core/synthetic/hairstyle.hpp"

namespace ss::cli {

namespace {

// The importable extensions, from the format table.
std::string import_extensions() {
  return extension_list([](const FileFormat&) { return true; });
}

const std::vector<OptionSpec> kStudioOptions = {
    {"demo", "STYLE", "open the demo scene: straight, wavy (default) or curly"},
    {"project", "FILE", "open a project (.ssproj)"},
    {"capture", "DIR",
     "open a capture folder (images/, masks/, sparse/0/; docs/capture-folder.md)"},
    {"workspace", "NAME", "start in " + workspace_key_list()},
    {"size", "WxH", "window size in pixels"},
    {"screenshot", "FILE",
     "write the window's pixels to FILE.png after --frames frames, then quit"},
    {"frames", "N", "frames to draw before --screenshot", "3"},
    {"isolated", "", "ignore saved settings and disable autosave"},
    {"demo-out", "DIR",
     "where the headless demo writes when no display exists (default ./strand-studio-demo)"}};

const std::vector<OptionSpec> kSnapshotOptions = {
    {"project", "FILE", "render this project (.ssproj)"},
    {"demo", "STYLE", "render the demo scene: straight, wavy or curly"},
    {"capture", "DIR", "render a capture folder (docs/capture-folder.md)"},
    {"scan", "DIR", "scan a time-of-flight capture (docs/scan-format.md) and show the result"},
    {"scan-iterations", "N", "with --scan: refinement iterations", "7"},
    {"import", "FILE",
     "import FILE into the scene first, as detected (repeatable; " + import_extensions() + ")", "",
     true},
    {"workspace", "NAME", workspace_key_list() + " (default groom; scan with --scan)"},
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
    {"fit-strands", "K", "with --fit-iteration: strands fitted", "1000"},
    {"score-sets", "",
     "fit workspace with --capture: score every strand set (ground truth, imports) against the "
     "capture, side by side"},
    {"no-mip", "", "gaussians without the 2D Mip filter (to see the aliasing it removes)"},
    {"orbit", "AZ,EL,DIST", "orbit view: azimuth and elevation in degrees, distance in metres"},
    {"size", "WxH", "image size in pixels", "1280x720"},
    {"no-ui", "", "render the viewport alone, without the studio's panels"},
    {"out", "FILE.png", "output image (optional with --compare)"},
    {"compare", "GOLDEN.png",
     "compare the picture with GOLDEN: exit 1 when it differs beyond --tolerance, 2 on errors "
     "(docs/screenshot-regression.md)"},
    tolerance_option(),
    diff_option("with --compare: write the diff image there (default on failure: OUT.diff.png "
                "next to --out)")};

const std::vector<OptionSpec> kDemoOptions = {
    {"out", "DIR", "output folder", "./strand-studio-demo"},
    {"style", "STYLE", "straight, wavy (default) or curly"},
    {"size", "WxH", "snapshot size (default 1280x720)"}};

constexpr std::size_t kMaxImportFiles = 256;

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
    {"json", "FILE", "also write the table as JSON (percent), keys 2/20, 3/30, 4/40"}};

struct MetricsCommand {
  std::string pred, gt;
  std::optional<std::string> json;
  MetricOptions options;
};

MetricsCommand parse_metrics(const Args& args) {
  const auto pred_path = args.get("pred"), gt_path = args.get("gt");
  if (!pred_path || !gt_path) throw UsageError("--pred FILE and --gt FILE are required");
  MetricsCommand c{*pred_path, *gt_path, args.get("json"), {}};
  if (auto s = args.get("scale")) {
    const auto v = parse_floats(*s, 1, "scale");
    if (v[0] <= 0) throw UsageError("--scale: must be positive");
    c.options.scale = v[0];
  }
  return c;
}

int metrics(const MetricsCommand& c) {
  if (c.json) check_output_path(*c.json);
  // Both files are taken as stored: no unit or axis guessing, so the comparison is exactly what
  // the files say (plus --scale on the prediction).
  StrandImportOptions as_stored;
  as_stored.scale = 1.f;
  as_stored.up = 'y';
  // The two files are read at once: most of the time is reading and parsing them.
  StrandSetData pred, gt;
  tbb::parallel_invoke([&] { pred = read_strands(c.pred, as_stored); },
                       [&] { gt = read_strands(c.gt, as_stored); });
  const auto scores = strand_prf(pred, gt, kDefaultMetricThresholds, c.options);
  std::printf("%-10s %10s %10s %10s\n", "threshold", "precision", "recall", "F-score");
  for (std::size_t i = 0; i < scores.size(); ++i) {
    const MetricThreshold& t = kDefaultMetricThresholds[i];
    char name[32];
    std::snprintf(name, sizeof(name), "%g mm/%g°", t.radius_m * 1e3, t.angle_deg);
    std::printf("%-11s %9.2f%% %9.2f%% %9.2f%%\n", name, 100 * scores[i].precision,
                100 * scores[i].recall, 100 * scores[i].f);
  }
  if (c.json) {
    write_file_atomic(*c.json, prf_table_json(scores).dump(2) + "\n");
    std::cout << "wrote " << *c.json << "\n";
  }
  return 0;
}

struct SnapshotCommand {
  SnapshotRequest request;
  std::filesystem::path out;               // empty with --compare and no --out
  std::optional<RegressionOptions> check;  // --compare
};

CaptureLayerToggles parse_layers(const std::string& list) {
  CaptureLayerToggles t;
  t.photo = false;
  std::stringstream words(list);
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
  return t;
}

// What is rendered: the source, the workspace and the capture picture's layers.
void parse_snapshot_scene(const Args& args, SnapshotRequest& request) {
  for (const std::string& file : args.get_all("import")) {
    if (!is_importable_file(file))
      throw UsageError("--import " + file + ": cannot import this kind of file (" +
                       import_extensions() + ")");
    request.imports.push_back(file);
  }
  const int sources =
      args.has("project") + args.has("demo") + args.has("capture") + args.has("scan");
  if (sources > 1 || (sources == 0 && request.imports.empty()))
    throw UsageError(
        "give exactly one of --project FILE, --demo STYLE, --capture DIR or --scan DIR (or "
        "only --import FILE)");
  if (auto s = args.get("scan")) request.scan = *s;
  if (auto p = args.get("project")) request.project = *p;
  if (auto d = args.get("demo")) request.demo = *d;
  if (auto c = args.get("capture")) request.capture = *c;
  request.image_view = args.has("image-view");
  request.compute_maps = args.has("compute-maps");
  request.fibres = args.has("fibres");
  if (auto list = args.get("layers")) {
    if (!request.image_view) throw UsageError("--layers needs --image-view");
    request.layers = parse_layers(*list);
  }
  if (request.image_view && request.camera < 0 && !args.has("camera")) request.camera = 0;
  request.workspace = workspace_option(args);
  if (!request.scan.empty() && !args.has("workspace")) request.workspace = Workspace::Scan;
  if (auto n = args.get("scan-iterations")) {
    if (request.scan.empty()) throw UsageError("--scan-iterations needs --scan DIR");
    request.scan_iterations = static_cast<int>(parse_count_in(*n, "--scan-iterations", 0, 50));
  }
}

// Where the picture is taken from and how strands are drawn.
void parse_snapshot_view(const Args& args, SnapshotRequest& request) {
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
}

// The fit and animate states the snapshot waits for.
void parse_snapshot_jobs(const Args& args, SnapshotRequest& request) {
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
  if (args.has("score-sets")) {
    if (request.workspace != Workspace::Fit || request.capture.empty())
      throw UsageError("--score-sets needs --workspace fit and --capture DIR");
    request.score_sets = true;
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
}

bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ea, eb;
  const auto ca = std::filesystem::weakly_canonical(a, ea);
  const auto cb = std::filesystem::weakly_canonical(b, eb);
  return !ea && !eb && ca == cb;
}

// --compare, --tolerance and --diff. Without --diff a failing check leaves its diff next to
// --out, where a CI job already collects the picture.
std::optional<RegressionOptions> parse_snapshot_check(const Args& args,
                                                      const std::filesystem::path& out) {
  const auto golden = args.get("compare");
  if (!golden) {
    if (args.has("tolerance") || args.has("diff"))
      throw UsageError("--tolerance and --diff need --compare GOLDEN.png");
    return std::nullopt;
  }
  RegressionOptions o;
  o.golden = *golden;
  if (auto t = args.get("tolerance")) o.tolerance = parse_tolerance(*t);
  if (auto d = args.get("diff")) {
    o.diff = *d;
  } else if (!out.empty()) {
    o.diff = std::filesystem::path(out).replace_extension(".diff.png");
    o.diff_on_failure_only = true;
  }
  // Writing --out over the golden would silently accept whatever was rendered.
  for (const std::filesystem::path& p : {out, o.diff})
    if (!p.empty() && same_file(p, o.golden))
      throw UsageError(p.string() + " is the golden given to --compare");
  return o;
}

SnapshotCommand parse_snapshot(const Args& args) {
  SnapshotCommand c;
  parse_snapshot_scene(args, c.request);
  parse_snapshot_view(args, c.request);
  parse_snapshot_jobs(args, c.request);
  c.out = args.get("out").value_or("");
  c.check = parse_snapshot_check(args, c.out);
  if (c.out.empty() && !c.check)
    throw UsageError("--out FILE.png is required (or --compare GOLDEN.png)");
  return c;
}

// Renders the snapshot and writes --out when given.
Image8 render_to_out(const SnapshotCommand& c) {
  if (!c.out.empty()) check_output_path(c.out);
  SnapshotTimings t;
  Image8 image = render_snapshot(c.request, &t);
  const std::string size_and_time = std::to_string(c.request.width) + "x" +
                                    std::to_string(c.request.height) + ", " +
                                    std::to_string(static_cast<int>(t.total_ms)) + " ms";
  if (c.out.empty()) {
    std::cout << "rendered " << size_and_time << "\n";
  } else {
    write_png(c.out, image);
    std::cout << "wrote " << c.out.string() << " (" << size_and_time << ")\n";
  }
  return image;
}

// The golden is read and its size checked before rendering, so a wrong path fails at once.
int snapshot_and_check(const SnapshotCommand& c) {
  const RegressionOptions& o = *c.check;
  if (!o.diff.empty()) check_output_path(o.diff);
  const Image8 golden = read_png8(o.golden);
  require_golden_size(golden, o.golden, c.request.width, c.request.height);
  return report_regression(render_to_out(c), golden, o);
}

int snapshot(const SnapshotCommand& c) {
  if (!c.check) {
    render_to_out(c);
    return 0;
  }
  return failures_as_check_failed([&] { return snapshot_and_check(c); });
}

struct DemoCommand {
  std::string out = "strand-studio-demo", style = "wavy";
  int width = 1280, height = 720;
};

DemoCommand parse_demo(const Args& args) {
  DemoCommand c;
  if (auto s = args.get("size")) std::tie(c.width, c.height) = parse_size(*s, "size");
  if (auto s = args.get("style")) c.style = *s;
  if (auto o = args.get("out")) c.out = *o;
  return c;
}

int demo(const DemoCommand& c) {
  return run_headless_demo(c.out, c.style, c.width, c.height);
}

struct StudioCommand {
  WindowOptions window;
  std::string demo_out = "strand-studio-demo";
};

StudioCommand parse_studio(const Args& args) {
  StudioCommand c;
  WindowOptions& options = c.window;
  if (args.has("project") + args.has("demo") + args.has("capture") > 1)
    throw UsageError("give one of --project, --demo or --capture");
  if (auto p = args.get("project")) options.project = *p;
  if (auto d = args.get("capture")) options.capture = *d;
  if (auto d = args.get("demo")) options.demo = *d;
  synthetic::HairPreset preset;
  if (!synthetic::parse_hair_preset(options.demo, &preset))
    throw UsageError("--demo: unknown style '" + options.demo + "' (straight, wavy, curly)");
  if (args.has("workspace")) options.workspace = workspace_option(args);
  if (auto s = args.get("size")) std::tie(options.width, options.height) = parse_size(*s, "size");
  if (auto f = args.get("screenshot")) options.screenshot = *f;
  if (auto n = args.get("frames")) options.frames = std::max(1, parse_int(*n, "frames"));
  options.isolated = args.has("isolated") || !options.screenshot.empty();
  if (auto o = args.get("demo-out")) c.demo_out = *o;
  for (const std::string& file : args.positional()) {
    if (!is_importable_file(file))
      throw UsageError(file + ": cannot import this kind of file (" + import_extensions() + ")");
    options.imports.push_back(file);
  }
  options.empty_scene =
      !options.imports.empty() && !args.has("project") && !args.has("demo") && !args.has("capture");
  return c;
}

int studio(const StudioCommand& c) {
  if (!c.window.screenshot.empty()) check_output_path(c.window.screenshot);
  const int code = run_window(c.window);
  if (code != kNoDisplay) return code;
  if (!c.window.screenshot.empty()) {
    std::cerr << "strand-studio: no display available, so no window to take --screenshot of\n";
    return 1;
  }
  std::cerr << "strand-studio: no display available ($DISPLAY is unset or cannot be opened); "
               "running the headless demo instead\n";
  return run_headless_demo(c.demo_out, c.window.demo, 1280, 720);
}

void print_main_help() {
  std::cout << "Strand Studio " << SS_VERSION
            << ": capture, groom, fit and animate hair.\n\n"
               "usage: strand-studio [SUBCOMMAND] [OPTIONS]\n\nsubcommands:\n";
  std::size_t width = 0;
  for (const Subcommand& s : subcommands()) width = std::max(width, s.name.size());
  for (const Subcommand& s : subcommands())
    std::cout << "  " << s.name << std::string(width - s.name.size() + 2, ' ') << s.summary << "\n";
  std::cout << "\n`strand-studio SUBCOMMAND --help` describes each one.\n";
}

}  // namespace

const std::vector<Subcommand>& subcommands() {
  static const std::vector<Subcommand> table = {
      make_subcommand<StudioCommand>(
          "studio", "open the studio window (the default subcommand)",
          "strand-studio [studio] [--demo STYLE | --project FILE] [--workspace NAME] [FILE...]\n"
          "  FILE...: files to import into the scene, as detected (" +
              import_extensions() + ")",
          kStudioOptions, kMaxImportFiles, parse_studio, studio),
      make_subcommand<SnapshotCommand>(
          "snapshot", "render what the studio shows to a PNG, headless (OSMesa)",
          "strand-studio snapshot (--project P | --demo STYLE | --capture DIR | --scan DIR) "
          "[--import FILE]... "
          "--workspace NAME (--camera N | --orbit AZ,EL,DIST) --size WxH [--no-ui] --out FILE.png "
          "[--compare GOLDEN.png [--tolerance PIXEL[,AREA%]] [--diff OUT.png]]",
          kSnapshotOptions, 0, parse_snapshot, snapshot),
      make_subcommand<DemoCommand>(
          "demo", "write snapshots of every workspace of the demo and a timing report, headless",
          "strand-studio demo [--out DIR] [--style STYLE] [--size WxH]", kDemoOptions, 0,
          parse_demo, demo),
      convert_subcommand(),
      orient_subcommand(),
      synth_capture_subcommand(),
      tof_sim_subcommand(),
      scan_subcommand(),
      groom_subcommand(),
      simulate_subcommand(),
      train_dynamics_subcommand(),
      compare_subcommand(),
      fit_subcommand(),
      head_subcommand(),
      export_subcommand(),
      make_subcommand<MetricsCommand>(
          "metrics", "precision, recall and F-score of strands against a ground truth",
          "strand-studio metrics --pred A --gt B [--scale S] [--json FILE]", kMetricsOptions, 0,
          parse_metrics, metrics),
  };
  return table;
}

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
  for (const Subcommand& s : subcommands())
    if (s.name == name) return run_subcommand(s, rest);
  std::cerr << "strand-studio: unknown subcommand '" << name << "' (see --help)\n";
  return 2;
}

}  // namespace ss::cli
