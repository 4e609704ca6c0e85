#include "app/cli/simulate_command.hpp"

#include "core/anim/motion_presets.hpp"
#include "core/anim/pose_track_io.hpp"
#include "core/dynamics/simulate_job.hpp"
#include "core/io/animation_file.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/export_options.hpp"
#include "core/io/file_error.hpp"
#include "core/io/frame_write_queue.hpp"
#include "core/io/project_file.hpp"
#include "core/io/strand_file.hpp"

#include <tbb/global_control.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <nlohmann/json.hpp>

#include <cctype>
#include <chrono>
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

// The head motion as the words give it; turned into a track once the source is known.
struct TrackChoice {
  std::string name;  // preset, file or "project"
  std::optional<anim::MotionPreset> preset;
  std::optional<float> fps, amplitude, frequency;
  std::optional<Eigen::Vector3f> pivot;
  anim::PoseTrackReadOptions read;
};

struct SimulateCommand {
  std::optional<std::string> project, demo, report, model_file;
  std::uint64_t seed = 1;
  TrackChoice track;
  dynamics::SimulateJobOptions job;
  fs::path out;
  bool one_file = false;  // --out FILE.glb / FILE.usda: the whole sequence in one file
  std::string ext = ".hair";
  std::optional<ExportPreset> preset;
  std::optional<int> threads;
};

void parse_track(const Args& args, SimulateCommand& c) {
  TrackChoice& t = c.track;
  const auto name = args.get("track");
  if (!name) throw UsageError("--track PRESET|FILE is required");
  t.name = *name;
  if (anim::MotionPreset p; anim::parse_motion_preset(t.name, &p)) t.preset = p;
  if (!t.preset && t.name != "project" && !anim::is_pose_track_file(t.name))
    throw UsageError("--track: '" + t.name +
                     "' is no preset (nod, shake, turn, walk), 'project' or track file (.json "
                     ".csv .gltf .glb)");
  if (t.name == "project" && !c.project) throw UsageError("--track project needs --project");
  if (auto v = args.get("fps")) t.fps = parse_real_in(*v, "fps", 1, 1000);
  if (auto v = args.get("amplitude")) t.amplitude = parse_real_in(*v, "amplitude", 0, 10);
  if (auto v = args.get("frequency")) t.frequency = parse_real_in(*v, "frequency", 0, 100);
  if (auto v = args.get("pivot")) {
    const auto p3 = parse_floats(*v, 3, "pivot");
    t.pivot = Eigen::Vector3f(p3[0], p3[1], p3[2]);
  }
  if (!t.preset && (t.amplitude || t.frequency || t.pivot))
    throw UsageError("--amplitude, --frequency and --pivot go with a preset track");
  if (auto v = args.get("gltf-node")) t.read.gltf_node = *v;
  if (auto v = args.get("gltf-animation"))
    t.read.gltf_animation = static_cast<int>(parse_count_in(*v, "gltf-animation", 0, 1 << 20));
  if (t.fps) t.read.frames_per_second = *t.fps;
}

void parse_animation(const Args& args, SimulateCommand& c) {
  dynamics::HairAnimationOptions& o = c.job.animation;
  if (auto v = args.get("guides"))
    o.guide_count = static_cast<std::size_t>(parse_count_in(*v, "guides", 1, 1'000'000));
  if (auto v = args.get("substeps"))
    o.dynamics.substeps = static_cast<int>(parse_count_in(*v, "substeps", 1, 64));
  if (args.has("guide-collisions-only")) o.follow.collide = false;
  if (auto v = args.get("driver"))
    if (!dynamics::parse_guide_driver(*v, &o.driver))
      throw UsageError("--driver: unknown driver '" + *v + "' (simulate, learned, rigid)");
  c.model_file = args.get("model");
  if (o.driver == dynamics::GuideDriver::Learned && !c.model_file)
    throw UsageError("--driver learned needs --model FILE");
  if (c.model_file && o.driver != dynamics::GuideDriver::Learned)
    throw UsageError("--model goes with --driver learned");
}

// An --out that names a file simulate cannot write (a strand or scene file) rather than a folder.
bool looks_like_a_file(const fs::path& out) {
  std::string ext = out.extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  for (const char* e : {".gltf", ".usd", ".usdc", ".usdz", ".abc", ".fbx", ".json", ".ssproj"})
    if (ext == e) return true;
  return is_strand_write_file(out);
}

void parse_output(const Args& args, SimulateCommand& c) {
  const auto f = args.get("frames");
  if (!f) throw UsageError("--frames N is required");
  c.job.frames = static_cast<std::size_t>(parse_count_in(*f, "frames", 1, 100000));
  const auto o = args.get("out");
  if (!o) throw UsageError("--out DIR|FILE.glb|FILE.usda is required");
  c.out = *o;
  c.one_file = is_animation_file(c.out);
  if (!c.one_file && looks_like_a_file(c.out))
    throw UsageError("--out: '" + c.out.string() +
                     "' is no output of simulate: give a folder (one strand file per frame, see "
                     "--format) or a .glb or .usda file for the whole animation");
  c.report = args.get("report");
  if (auto v = args.get("format")) {
    if (c.one_file) throw UsageError("--format goes with a folder --out, not a .glb or .usda");
    c.ext = "." + *v;
    if (!is_strand_write_file("x" + c.ext))
      throw UsageError("--format: unknown strand format '" + *v + "' (hair, ply, data, bin, obj)");
  }
  if (auto v = args.get("preset")) {
    if (!c.one_file) throw UsageError("--preset goes with a .glb or .usda --out");
    const ExportPreset* p = find_export_preset(*v);
    if (!p)
      throw UsageError("--preset: unknown preset '" + *v + "' (" + export_preset_names() + ")");
    c.preset = *p;
  }
  if (auto v = args.get("threads"))
    c.threads = static_cast<int>(parse_count_in(*v, "threads", 1, 1024));
}

SimulateCommand parse_simulate(const Args& args) {
  SimulateCommand c;
  c.project = args.get("project");
  c.demo = args.get("demo");
  check_animation_source_args(c.project, c.demo);
  parse_track(args, c);
  parse_output(args, c);
  parse_animation(args, c);
  if (auto v = args.get("seed")) c.seed = parse_count_in(*v, "seed", 0, ~0ull);
  return c;
}

// The preset's track, or the project's, or the file read before the hairstyle was built.
PoseTrackData make_track(const SimulateCommand& c, const NamedSource& src,
                         std::optional<anim::PoseTrackFile>& file,
                         std::vector<std::string>& warnings) {
  const TrackChoice& t = c.track;
  if (t.preset) {
    anim::MotionPresetParams p = anim::motion_preset_params(*t.preset);
    p.frames = c.job.frames;
    if (t.fps) p.frames_per_second = *t.fps;
    if (t.amplitude) p.amplitude = *t.amplitude;
    if (t.frequency) p.frequency = *t.frequency;
    if (t.pivot) p.pivot = *t.pivot;
    return anim::make_motion_track(p);
  }
  if (t.name == "project") {
    const auto& track = src.source.track;
    if (!track || track->frame_count() == 0)
      throw std::runtime_error(*c.project + ": the project has no pose track with frames");
    PoseTrackData out = *track;
    warnings = anim::repair_pose_track(out, *c.project + " (pose track)");
    if (t.fps) out.frames_per_second = *t.fps;
    return out;
  }
  warnings = std::move(file->warnings);
  return std::move(file->track);
}

// Writes frame_0000.EXT ... (on the queue's thread).
struct FolderWriter {
  fs::path out;
  std::string ext;
  void operator()(std::size_t f, const anim::RigidPose&, const StrandSetData& strands) const {
    char name[64];
    std::snprintf(name, sizeof(name), "frame_%04zu", f);
    write_strands(out / (std::string(name) + ext), strands);
  }
};

// The one-file animation of `src`: its scene's meshes move with the head, the strand frames
// stand for the animated strand set. Guides and cameras stay out, as the Animate workspace's
// glTF export leaves them out: they would stand still while the head moves.
std::unique_ptr<AnimationFileWriter> open_one_file(const SimulateCommand& c, const NamedSource& src,
                                                   double frames_per_second) {
  SceneExportOptions options;
  options.guides = false;
  options.cameras = false;
  if (c.preset) options.preset = *c.preset;
  AnimationFileLayout layout;
  layout.frames = c.job.frames;
  layout.frames_per_second = frames_per_second;
  layout.rigid_nodes = src.source.head_meshes;
  layout.replaces = src.source.hair_node;
  if (const Node* hair = src.scene->find(src.source.hair_node)) layout.strands_name = hair->name;
  layout.strands = std::make_shared<const StrandSetData>(src.source.hair);
  return open_animation_file(c.out, *src.scene, options, layout);
}

// Where the frames go and how long writing took.
struct Output {
  std::unique_ptr<AnimationFileWriter> file;  // one-file output, else a folder
  std::unique_ptr<FrameWriteQueue> queue;     // after `file`: its thread writes into it
  ExportSummary summary;
  double finish_ms = 0;  // completing the one file after the last frame
};

Output open_output(const SimulateCommand& c, const NamedSource& src, double frames_per_second) {
  Output o;
  std::error_code ec;
  if (c.one_file) {
    if (c.out.has_parent_path()) fs::create_directories(c.out.parent_path(), ec);
    o.file = open_one_file(c, src, frames_per_second);
    AnimationFileWriter* file = o.file.get();
    o.queue = std::make_unique<FrameWriteQueue>(
        [file](std::size_t, const anim::RigidPose& pose, const StrandSetData& strands) {
          file->write_frame(pose, strands);
        });
    return o;
  }
  fs::create_directories(c.out, ec);
  if (!fs::is_directory(c.out)) throw FileError(c.out, "cannot create the output folder");
  o.queue = std::make_unique<FrameWriteQueue>(FolderWriter{c.out, c.ext});
  return o;
}

// Waits for the writer and completes the one file.
void finish_output(Output& o) {
  o.queue->finish();
  if (o.file) {
    const auto t0 = Clock::now();
    o.summary = o.file->finish();
    o.finish_ms = ms_since(t0);
  }
}

// Keeps freed frame-sized buffers in the heap. glibc hands each frame's buffers (a 24 MB .hair
// is built and copied twice) back to the kernel when freed and faults the next frame's in page
// by page; on a virtual machine those faults cost more than the copies (a 10,000 x 100 .hair
// frame took 265 ms to write, 60 ms with the buffers kept).
void keep_frame_buffers() {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

std::size_t thread_count() {
  return static_cast<std::size_t>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

// Time the simulation thread spent on the writer's behalf: copying frames into the queue,
// waiting for a free slot, for the last frames, and completing the one file.
double held_ms(const Output& o) {
  return o.queue->wait_ms() + o.finish_ms;
}

void print_output(const SimulateCommand& c, const dynamics::SimulateJobResult& r, const Output& o) {
  const double frames = static_cast<double>(r.frames);
  char line[256];
  std::snprintf(line, sizeof(line),
                "writing: %.2f ms per frame on the writer thread; the simulation thread spent "
                "%.2f ms per frame handing frames over and waiting for it\n",
                (o.queue->write_ms() + o.finish_ms) / frames, held_ms(o) / frames);
  std::cout << line;
  if (!c.one_file) {
    std::cout << "wrote " << r.frames << " frames to " << c.out.string() << " (frame_0000" << c.ext
              << " ...)\n";
    return;
  }
  std::error_code ec;
  const auto bytes = fs::file_size(c.out, ec);
  std::snprintf(line, sizeof(line), " (%.1f MB)", ec ? 0.0 : static_cast<double>(bytes) / 1e6);
  std::cout << "wrote " << o.summary.animated_frames << " frames to " << c.out.string() << line
            << ": " << o.summary.meshes << " mesh(es) moving with the head, " << o.summary.segments
            << " strand segments per frame\n";
  for (const std::string& note : o.summary.notes) std::cout << "note: " << note << "\n";
}

void print_summary(const SimulateCommand& c, const dynamics::SimulateJobResult& r) {
  const dynamics::StageTimes& m = r.mean_times;
  char line[512];
  std::snprintf(line, sizeof(line),
                "%zu frames at %.4g fps, %zu guides (%s), %d substeps, %zu threads: %.2f ms per "
                "frame (root transform %.2f, guide sim %.2f, collisions %.2f, follow %.2f)\n",
                r.frames, r.frames_per_second, r.guides,
                dynamics::guide_driver_name(c.job.animation.driver),
                c.job.animation.dynamics.substeps, thread_count(), m.total_ms(),
                m.root_transform_ms, m.guide_sim_ms, m.collisions_ms, m.follow_ms);
  std::cout << line;
  const dynamics::FrameMeasures& checks = r.measures;
  std::snprintf(line, sizeof(line),
                "max segment length error %.3g (relative), max penetration %.3g mm (%zu "
                "point-frames inside), roots off the scalp by at most %.3g mm\n",
                checks.max_segment_length_error, 1e3 * checks.max_penetration_m,
                checks.penetrating_points, 1e3 * checks.max_root_error_m);
  std::cout << line;
  if (r.teleported_frames)
    std::cout << "note: " << r.teleported_frames << " frames jumped and teleported the hair\n";
}

nlohmann::json simulate_report(const SimulateCommand& c, const NamedSource& src,
                               const dynamics::SimulateJobResult& r, const Output& o,
                               double bake_ms) {
  const double frames = static_cast<double>(r.frames);
  const dynamics::StageTimes& m = r.mean_times;
  const dynamics::FrameMeasures& checks = r.measures;
  const nlohmann::json stages = {{"root_transform", m.root_transform_ms},
                                 {"guide_sim", m.guide_sim_ms},
                                 {"collisions", m.collisions_ms},
                                 {"follow", m.follow_ms}};
  return {{"source", src.name},
          {"collider", src.source.collider_note},
          {"track", c.track.name},
          {"frames", r.frames},
          {"frames_per_second", r.frames_per_second},
          {"strands", src.source.hair.strand_count()},
          {"points", src.source.hair.point_count()},
          {"guides", r.guides},
          {"substeps", c.job.animation.dynamics.substeps},
          {"driver", dynamics::guide_driver_name(c.job.animation.driver)},
          {"model", c.model_file.value_or(std::string())},
          {"strand_collisions", c.job.animation.follow.collide},
          {"threads", thread_count()},
          {"ms_per_frame", m.total_ms()},
          {"ms_per_frame_by_stage", stages},
          {"max_segment_length_error", checks.max_segment_length_error},
          {"max_penetration_m", checks.max_penetration_m},
          {"penetrating_point_frames", checks.penetrating_points},
          {"max_root_error_m", checks.max_root_error_m},
          {"teleported_frames", r.teleported_frames},
          {"setup_ms", r.setup_ms},
          {"output", c.out.string()},
          {"write_ms_per_frame", (o.queue->write_ms() + o.finish_ms) / frames},
          {"writer_wait_ms_per_frame", held_ms(o) / frames},
          {"bake_ms", bake_ms},
          {"warnings", r.warnings}};
}

int simulate(const SimulateCommand& command) {
  SimulateCommand c = command;
  std::optional<tbb::global_control> limit;
  if (c.threads)
    limit.emplace(tbb::global_control::max_allowed_parallelism,
                  static_cast<std::size_t>(*c.threads));
  // A track file and a model are read first: a bad one fails before the hairstyle is built.
  std::optional<anim::PoseTrackFile> file;
  if (!c.track.preset && c.track.name != "project")
    file = anim::read_pose_track(c.track.name, c.track.read);
  if (c.model_file)
    c.job.animation.model = std::make_shared<const dynamics::InertialModel>(
        dynamics::load_inertial_model(*c.model_file));
  const NamedSource src =
      c.demo ? demo_animation_source(*c.demo, c.seed) : project_animation_source(*c.project);
  std::cout << src.name << ": " << src.source.hair.strand_count() << " strands, "
            << src.source.hair.point_count() << " points; collides with "
            << src.source.collider_note << "\n";
  std::vector<std::string> warnings;
  const PoseTrackData track = make_track(c, src, file, warnings);
  for (const auto& w : warnings) std::cout << "warning: " << w << "\n";
  keep_frame_buffers();
  const auto t0 = Clock::now();
  Output output = open_output(c, src, track.frames_per_second);
  dynamics::SimulateJobResult r = dynamics::run_simulate_job(
      src.source, track, c.job, nullptr, [&](std::size_t f, const dynamics::HairAnimation& a) {
        output.queue->push(f, a.pose(), a.strands());
      });
  finish_output(output);
  const double bake_ms = ms_since(t0);
  for (const auto& w : r.warnings) std::cout << "warning: " << w << "\n";
  r.warnings.insert(r.warnings.begin(), warnings.begin(), warnings.end());
  print_summary(c, r);
  print_output(c, r, output);
  if (c.report) {
    write_file_atomic(*c.report, simulate_report(c, src, r, output, bake_ms).dump(2) + "\n");
    std::cout << "wrote " << *c.report << "\n";
  }
  return 0;
}

}  // namespace

NamedSource demo_animation_source(const std::string& style, std::uint64_t seed) {
  synthetic::HairPreset preset;
  if (!synthetic::parse_hair_preset(style, &preset))
    throw UsageError("--demo: unknown style '" + style + "' (straight, wavy, curly)");
  auto scene = std::make_shared<Scene>();
  dynamics::AnimationSource source = dynamics::demo_animation_source(preset, seed, scene.get());
  return {"demo " + style, std::move(source), std::move(scene)};
}

void check_animation_source_args(const std::optional<std::string>& project,
                                 const std::optional<std::string>& demo) {
  if ((project ? 1 : 0) + (demo ? 1 : 0) != 1)
    throw UsageError("give exactly one of --project P or --demo STYLE");
  synthetic::HairPreset preset;
  if (demo && !synthetic::parse_hair_preset(*demo, &preset))
    throw UsageError("--demo: unknown style '" + *demo + "' (straight, wavy, curly)");
}

NamedSource project_animation_source(const fs::path& path) {
  auto owned = std::make_shared<Scene>();
  Scene& scene = *owned;
  load_project(path, scene);
  NamedSource s;
  try {
    s.source = dynamics::animation_source(scene);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path.string() + ": " + e.what());
  }
  for (const std::string& note : s.source.notes) std::cout << "note: " << note << "\n";
  s.name = path.string() + " (strand set '" + scene.find(s.source.hair_node)->name + "')";
  s.scene = std::move(owned);
  return s;
}

const Subcommand& simulate_subcommand() {
  static const dynamics::SimulateJobOptions kDefaults;
  static const Subcommand command = make_subcommand<SimulateCommand>(
      "simulate", kSimulateSummary, kSimulateUsage,
      {
          {"project", "P", "animate the first strand set of this project (.ssproj)"},
          {"demo", "STYLE", "animate the demo hairstyle: straight, wavy or curly"},
          {"track", "PRESET|FILE",
           "head motion: nod, shake, turn, walk, a track file (.json .csv .gltf .glb) or "
           "'project'"},
          {"frames", "N", "frames to bake (frame 0 is the groom at rest)"},
          {"out", "DIR|FILE",
           "output folder for frame_0000.hair ..., or one .glb or .usda file for the whole "
           "animation"},
          {"report", "FILE.json", "write timings and checks as JSON"},
          {"fps", "F", "frame rate of a preset (default 30), or resampling rate of a glTF track"},
          {"amplitude", "A", "preset amplitude: radians (nod, shake, turn) or metres (walk)"},
          {"frequency", "HZ", "preset frequency"},
          {"pivot", "X,Y,Z", "preset rotation centre in metres", "the demo's neck"},
          {"gltf-node", "NAME", "glTF track: the animated node", "the first animated"},
          {"gltf-animation", "I", "glTF track: the animation index", "0"},
          {"guides", "G", "simulated guides", default_text(kDefaults.animation.guide_count)},
          {"substeps", "S", "simulation substeps per frame",
           default_text(kDefaults.animation.dynamics.substeps)},
          {"guide-collisions-only", "",
           "collide only the guides, not the strands that follow them"},
          {"driver", "D",
           "what moves the guides: simulate (default), learned (needs --model) or rigid (no "
           "dynamics)"},
          {"model", "FILE",
           "learned inertial model written by train-dynamics (with --driver learned)"},
          {"format", "EXT", "frame file format in a folder: hair (default), ply, data, bin or obj"},
          {"preset", "NAME",
           "units and axes of the tool opening a .glb or .usda: studio (default), blender, "
           "unreal, maya or houdini (glTF stays metres, y up, and records the preset)"},
          {"seed", "S", "demo seed", "1"},
          {"threads", "T", "worker threads (default: all cores)"},
      },
      0, parse_simulate, simulate);
  return command;
}

const std::vector<OptionSpec>& simulate_options() {
  return simulate_subcommand().options;
}

int run_simulate(const std::vector<std::string>& words) {
  return run_subcommand(simulate_subcommand(), words);
}

}  // namespace ss::cli
