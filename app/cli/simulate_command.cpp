#include "app/cli/simulate_command.hpp"

#include "core/dynamics/animation_source.hpp"

#include "core/anim/motion_presets.hpp"
#include "core/anim/pose_track_io.hpp"
#include "core/dynamics/hair_animation.hpp"
#include "core/geom/surface_query.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/project_file.hpp"
#include "core/io/strand_file.hpp"
#include "core/synthetic/demo_scene.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

namespace ss::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

}  // namespace

AnimationSource demo_animation_source(const std::string& style, std::uint64_t seed) {
  synthetic::HairPreset preset;
  if (!synthetic::parse_hair_preset(style, &preset))
    throw UsageError("--demo: unknown style '" + style + "' (straight, wavy, curly)");
  Scene scene;
  const synthetic::DemoNodes nodes = synthetic::build_demo_scene(scene, preset, seed);
  AnimationSource s;
  s.name = "demo " + style;
  s.hair = *scene.find(nodes.hair)->as<StrandSetData>();
  synthetic::HeadParams head;
  head.seed = seed;
  Eigen::Vector3f lo, hi;
  dynamics::strand_reach_box(s.hair, &lo, &hi);
  s.collider = std::make_shared<dynamics::BodyCollider>(
      dynamics::collider_from_shape(synthetic::HeadShape(head), lo, hi));
  s.collider_note = "the analytic demo bust";
  return s;
}

void check_animation_source_args(const std::optional<std::string>& project,
                                 const std::optional<std::string>& demo) {
  if ((project ? 1 : 0) + (demo ? 1 : 0) != 1)
    throw UsageError("give exactly one of --project P or --demo STYLE");
  synthetic::HairPreset preset;
  if (demo && !synthetic::parse_hair_preset(*demo, &preset))
    throw UsageError("--demo: unknown style '" + *demo + "' (straight, wavy, curly)");
}

AnimationSource project_animation_source(const fs::path& path) {
  Scene scene;
  load_project(path, scene);
  dynamics::AnimationSource found;
  try {
    found = dynamics::animation_source(scene);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path.string() + ": " + e.what());
  }
  for (const std::string& note : found.notes) std::cout << "note: " << note << "\n";
  AnimationSource s;
  s.name = path.string() + " (strand set '" + scene.find(found.hair_node)->name + "')";
  s.hair = std::move(found.hair);
  s.collider = found.collider;
  s.collider_note = found.collider_note;
  s.project_track = found.track;
  return s;
}

const std::vector<OptionSpec>& simulate_options() {
  static const std::vector<OptionSpec> options = {
      {"project", "P", "animate the first strand set of this project (.ssproj)"},
      {"demo", "STYLE", "animate the demo hairstyle: straight, wavy or curly"},
      {"track", "PRESET|FILE",
       "head motion: nod, shake, turn, walk, a track file (.json .csv .gltf .glb) or 'project'"},
      {"frames", "N", "frames to bake (frame 0 is the groom at rest)"},
      {"out", "DIR", "output folder for frame_0000.hair ..."},
      {"report", "FILE.json", "write timings and checks as JSON"},
      {"fps", "F", "frame rate of a preset (default 30), or resampling rate of a glTF track"},
      {"amplitude", "A", "preset amplitude: radians (nod, shake, turn) or metres (walk)"},
      {"frequency", "HZ", "preset frequency"},
      {"pivot", "X,Y,Z", "preset rotation centre in metres (default the demo's neck)"},
      {"gltf-node", "NAME", "glTF track: the animated node (default the first animated)"},
      {"gltf-animation", "I", "glTF track: the animation index (default 0)"},
      {"guides", "G", "simulated guides (default 1000)"},
      {"substeps", "S", "simulation substeps per frame (default 2)"},
      {"guide-collisions-only", "", "collide only the guides, not the strands that follow them"},
      {"driver", "D",
       "what moves the guides: simulate (default), learned (needs --model) or rigid (no dynamics)"},
      {"model", "FILE", "learned inertial model written by train-dynamics (with --driver learned)"},
      {"format", "EXT", "frame file format: hair (default), ply, data, bin or obj"},
      {"seed", "S", "demo seed (default 1)"},
      {"threads", "T", "worker threads (default: all cores)"},
      {"help", "", "show this help"}};
  return options;
}

int run_simulate(const std::vector<std::string>& words) {
  std::optional<std::string> project, demo, report;
  std::string track_name, ext = ".hair";
  fs::path out;
  std::size_t frames = 0;
  std::uint64_t seed = 1;
  std::optional<float> fps, amplitude, frequency;
  std::optional<Eigen::Vector3f> pivot;
  anim::PoseTrackReadOptions read_options;
  dynamics::HairAnimationOptions options;
  options.follow.collide = true;
  std::optional<int> threads;
  std::optional<std::string> model_file;
  try {
    const Args args(words, simulate_options(), 0);
    if (args.has("help")) {
      std::cout << "usage: " << kSimulateUsage << "\n\n"
                << kSimulateSummary << "\n\noptions:\n"
                << options_help(simulate_options());
      return 0;
    }
    project = args.get("project");
    demo = args.get("demo");
    check_animation_source_args(project, demo);
    const auto t = args.get("track");
    if (!t) throw UsageError("--track PRESET|FILE is required");
    track_name = *t;
    anim::MotionPreset preset;
    const bool is_preset = anim::parse_motion_preset(track_name, &preset);
    if (!is_preset && track_name != "project" && !anim::is_pose_track_file(track_name))
      throw UsageError("--track: '" + track_name +
                       "' is no preset (nod, shake, turn, walk), 'project' or track file (.json "
                       ".csv .gltf .glb)");
    if (track_name == "project" && !project) throw UsageError("--track project needs --project");
    const auto f = args.get("frames");
    if (!f) throw UsageError("--frames N is required");
    frames = static_cast<std::size_t>(parse_count_in(*f, "frames", 1, 100000));
    const auto o = args.get("out");
    if (!o) throw UsageError("--out DIR is required");
    out = *o;
    report = args.get("report");
    if (auto v = args.get("fps")) fps = parse_real_in(*v, "fps", 1, 1000);
    if (auto v = args.get("amplitude")) amplitude = parse_real_in(*v, "amplitude", 0, 10);
    if (auto v = args.get("frequency")) frequency = parse_real_in(*v, "frequency", 0, 100);
    if (auto v = args.get("pivot")) {
      const auto p3 = parse_floats(*v, 3, "pivot");
      pivot = Eigen::Vector3f(p3[0], p3[1], p3[2]);
    }
    if (!is_preset && (amplitude || frequency || pivot))
      throw UsageError("--amplitude, --frequency and --pivot go with a preset track");
    if (auto v = args.get("gltf-node")) read_options.gltf_node = *v;
    if (auto v = args.get("gltf-animation"))
      read_options.gltf_animation =
          static_cast<int>(parse_count_in(*v, "gltf-animation", 0, 1 << 20));
    if (fps) read_options.frames_per_second = *fps;
    if (auto v = args.get("guides"))
      options.guide_count = static_cast<std::size_t>(parse_count_in(*v, "guides", 1, 1'000'000));
    if (auto v = args.get("substeps"))
      options.dynamics.substeps = static_cast<int>(parse_count_in(*v, "substeps", 1, 64));
    if (args.has("guide-collisions-only")) options.follow.collide = false;
    if (auto v = args.get("format")) {
      ext = "." + *v;
      if (!is_strand_file("x" + ext))
        throw UsageError("--format: unknown strand format '" + *v +
                         "' (hair, ply, data, bin, obj)");
    }
    if (auto v = args.get("driver"))
      if (!dynamics::parse_guide_driver(*v, &options.driver))
        throw UsageError("--driver: unknown driver '" + *v + "' (simulate, learned, rigid)");
    model_file = args.get("model");
    if (options.driver == dynamics::GuideDriver::Learned && !model_file)
      throw UsageError("--driver learned needs --model FILE");
    if (model_file && options.driver != dynamics::GuideDriver::Learned)
      throw UsageError("--model goes with --driver learned");
    if (auto v = args.get("seed")) seed = parse_count_in(*v, "seed", 0, ~0ull);
    if (auto v = args.get("threads"))
      threads = static_cast<int>(parse_count_in(*v, "threads", 1, 1024));
  } catch (const UsageError& e) {
    std::cerr << "strand-studio simulate: " << e.what() << " (see --help)\n";
    return 2;
  }

  try {
    std::optional<tbb::global_control> limit;
    if (threads)
      limit.emplace(tbb::global_control::max_allowed_parallelism,
                    static_cast<std::size_t>(*threads));
    const auto t0 = Clock::now();
    // A track file is read first: a bad one fails before the hairstyle is built.
    std::optional<anim::PoseTrackFile> track_file;
    anim::MotionPreset preset;
    const bool is_preset = anim::parse_motion_preset(track_name, &preset);
    if (!is_preset && track_name != "project")
      track_file = anim::read_pose_track(track_name, read_options);
    // So is the model.
    if (model_file)
      options.model = std::make_shared<const dynamics::InertialModel>(
          dynamics::load_inertial_model(*model_file));
    AnimationSource src =
        demo ? demo_animation_source(*demo, seed) : project_animation_source(*project);
    std::cout << src.name << ": " << src.hair.strand_count() << " strands, "
              << src.hair.point_count() << " points; collides with " << src.collider_note << "\n";

    // The track.
    PoseTrackData track;
    std::vector<std::string> warnings;
    if (is_preset) {
      anim::MotionPresetParams p = anim::motion_preset_params(preset);
      p.frames = frames;
      if (fps) p.frames_per_second = *fps;
      if (amplitude) p.amplitude = *amplitude;
      if (frequency) p.frequency = *frequency;
      if (pivot) p.pivot = *pivot;
      track = anim::make_motion_track(p);
    } else if (track_name == "project") {
      if (!src.project_track || src.project_track->frame_count() == 0)
        throw std::runtime_error(*project + ": the project has no pose track with frames");
      track = *src.project_track;
      warnings = anim::repair_pose_track(track, *project + " (pose track)");
      if (fps) track.frames_per_second = *fps;
    } else {
      track = std::move(track_file->track);
      warnings = std::move(track_file->warnings);
    }
    if (track.frame_count() < frames)
      warnings.push_back(track_name + ": " + std::to_string(track.frame_count()) + " frames for " +
                         std::to_string(frames) + " asked; the last pose is held");
    if (options.model &&
        std::abs(options.model->frame_seconds * track.frames_per_second - 1.0) > 1e-3)
      warnings.push_back(*model_file + ": trained at " +
                         std::to_string(1.0 / options.model->frame_seconds) +
                         " fps, the track runs at " + std::to_string(track.frames_per_second) +
                         " fps; the learned motion will be off");
    for (const auto& w : warnings) std::cout << "warning: " << w << "\n";

    dynamics::HairAnimation animation(src.hair, src.collider, options);
    for (const auto& w : animation.warnings()) {
      std::cout << "note: " << w << "\n";
      warnings.push_back(w);
    }
    const double setup_ms = ms_since(t0);
    std::error_code ec;
    fs::create_directories(out, ec);
    if (!fs::is_directory(out)) throw FileError(out, "cannot create the output folder");

    dynamics::StageTimes sum;
    dynamics::FrameMeasures checks;
    double write_ms = 0;
    std::size_t teleports = 0;
    const double dt = 1.0 / track.frames_per_second;
    for (std::size_t f = 0; f < frames; ++f) {
      const anim::RigidPose pose = anim::sample_pose(track, static_cast<double>(f));
      if (f == 0) {
        animation.reset(pose, dt);
      } else {
        teleports += animation.step(pose, dt) ? 1 : 0;
        sum += animation.last_times();
      }
      checks.merge(animation.measure());
      char name[64];
      std::snprintf(name, sizeof(name), "frame_%04zu", f);
      const auto w0 = Clock::now();
      write_strands(out / (std::string(name) + ext), animation.strands());
      write_ms += ms_since(w0);
    }
    const double stepped = frames > 1 ? static_cast<double>(frames - 1) : 1.0;
    char line[512];
    std::snprintf(line, sizeof(line),
                  "%zu frames at %.4g fps, %zu guides (%s), %d substeps, %zu threads: %.2f ms per "
                  "frame (root transform %.2f, guide sim %.2f, collisions %.2f, follow %.2f)\n",
                  frames, track.frames_per_second, animation.simulator().guide_count(),
                  dynamics::guide_driver_name(options.driver), options.dynamics.substeps,
                  static_cast<std::size_t>(tbb::global_control::active_value(
                      tbb::global_control::max_allowed_parallelism)),
                  sum.total_ms() / stepped, sum.root_transform_ms / stepped,
                  sum.guide_sim_ms / stepped, sum.collisions_ms / stepped, sum.follow_ms / stepped);
    std::cout << line;
    std::snprintf(line, sizeof(line),
                  "max segment length error %.3g (relative), max penetration %.3g mm (%zu "
                  "point-frames inside), roots off the scalp by at most %.3g mm\n",
                  checks.max_segment_length_error, 1e3 * checks.max_penetration_m,
                  checks.penetrating_points, 1e3 * checks.max_root_error_m);
    std::cout << line;
    if (teleports) std::cout << "note: " << teleports << " frames jumped and teleported the hair\n";
    std::cout << "wrote " << frames << " frames to " << out.string() << " (frame_0000" << ext
              << " ...)\n";

    if (report) {
      nlohmann::json stages = {{"root_transform", sum.root_transform_ms / stepped},
                               {"guide_sim", sum.guide_sim_ms / stepped},
                               {"collisions", sum.collisions_ms / stepped},
                               {"follow", sum.follow_ms / stepped}};
      nlohmann::json j = {{"source", src.name},
                          {"collider", src.collider_note},
                          {"track", track_name},
                          {"frames", frames},
                          {"frames_per_second", track.frames_per_second},
                          {"strands", src.hair.strand_count()},
                          {"points", src.hair.point_count()},
                          {"guides", animation.simulator().guide_count()},
                          {"substeps", options.dynamics.substeps},
                          {"driver", dynamics::guide_driver_name(options.driver)},
                          {"model", model_file ? *model_file : std::string()},
                          {"strand_collisions", options.follow.collide},
                          {"threads", tbb::global_control::active_value(
                                          tbb::global_control::max_allowed_parallelism)},
                          {"ms_per_frame", sum.total_ms() / stepped},
                          {"ms_per_frame_by_stage", stages},
                          {"max_segment_length_error", checks.max_segment_length_error},
                          {"max_penetration_m", checks.max_penetration_m},
                          {"penetrating_point_frames", checks.penetrating_points},
                          {"max_root_error_m", checks.max_root_error_m},
                          {"teleported_frames", teleports},
                          {"setup_ms", setup_ms},
                          {"write_ms_per_frame", write_ms / static_cast<double>(frames)},
                          {"warnings", warnings}};
      write_file_atomic(*report, j.dump(2) + "\n");
      std::cout << "wrote " << *report << "\n";
    }
    return 0;
  } catch (const UsageError& e) {
    std::cerr << "strand-studio simulate: " << e.what() << " (see --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "strand-studio simulate: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace ss::cli
