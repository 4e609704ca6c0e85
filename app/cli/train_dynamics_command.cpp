#include "app/cli/train_dynamics_command.hpp"

#include "app/cli/simulate_command.hpp"
#include "core/anim/pose_track_io.hpp"
#include "core/dynamics/train_dynamics_job.hpp"
#include "core/io/atomic_file.hpp"

#include <tbb/global_control.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

namespace ss::cli {

namespace {

namespace fs = std::filesystem;

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, sep))
    if (!part.empty()) parts.push_back(part);
  return parts;
}

std::string widths_text(const std::vector<int>& widths) {
  std::string out;
  for (int w : widths) {
    if (!out.empty()) out += ',';
    out += std::to_string(w);
  }
  return out;
}

struct TrainCommand {
  std::optional<std::string> project, demo, report;
  std::vector<std::string> track_files;
  fs::path out;
  std::optional<int> threads;
  dynamics::TrainDynamicsJobOptions job;
};

void parse_motion(const Args& args, TrainCommand& c) {
  if (auto files = args.get("track-files")) {
    if (args.has("tracks") || args.has("frames") || args.has("fps"))
      throw UsageError("--tracks, --frames and --fps go with preset motions, not --track-files");
    c.track_files = split(*files, ',');
    if (c.track_files.size() < 2)
      throw UsageError("--track-files: give two files or more (the last one is held out)");
    for (const auto& f : c.track_files)
      if (!anim::is_pose_track_file(f))
        throw UsageError("--track-files: '" + f + "' is no track file (.json .csv .gltf .glb)");
  }
  if (auto v = args.get("tracks"))
    c.job.tracks_per_preset = static_cast<std::size_t>(parse_count_in(*v, "tracks", 1, 100));
  if (auto v = args.get("frames"))
    c.job.frames = static_cast<std::size_t>(parse_count_in(*v, "frames", 3, 100000));
  if (auto v = args.get("fps")) c.job.frames_per_second = parse_real_in(*v, "fps", 1, 1000);
  if (auto v = args.get("guides"))
    c.job.guide_count = static_cast<std::size_t>(parse_count_in(*v, "guides", 1, 1'000'000));
}

void parse_training(const Args& args, dynamics::InertialTrainOptions& o) {
  if (auto v = args.get("training-guides"))
    o.training_guides =
        static_cast<std::size_t>(parse_count_in(*v, "training-guides", 1, 1'000'000));
  if (auto v = args.get("hidden")) {
    o.hidden.clear();
    for (const auto& w : split(*v, ','))
      o.hidden.push_back(static_cast<int>(parse_count_in(w, "hidden", 1, 4096)));
    if (o.hidden.empty() || o.hidden.size() > 14) throw UsageError("--hidden: give 1 to 14 widths");
  }
  if (auto v = args.get("epochs"))
    o.epochs = static_cast<int>(parse_count_in(*v, "epochs", 1, 100000));
  if (auto v = args.get("batches"))
    o.batches_per_epoch = static_cast<std::size_t>(parse_count_in(*v, "batches", 1, 1 << 24));
  if (auto v = args.get("batch-size"))
    o.batch_size = static_cast<std::size_t>(parse_count_in(*v, "batch-size", 1, 1 << 20));
  if (auto v = args.get("learning-rate"))
    o.learning_rate = static_cast<float>(parse_real_in(*v, "learning-rate", 1e-7, 1));
  if (auto v = args.get("seed")) o.seed = parse_count_in(*v, "seed", 0, ~0ull);
}

TrainCommand parse_train(const Args& args) {
  TrainCommand c;
  c.project = args.get("project");
  c.demo = args.get("demo");
  check_animation_source_args(c.project, c.demo);
  const auto o = args.get("out");
  if (!o) throw UsageError("--out MODEL is required");
  c.out = *o;
  c.report = args.get("report");
  parse_motion(args, c);
  parse_training(args, c.job.train);
  if (auto v = args.get("threads"))
    c.threads = static_cast<int>(parse_count_in(*v, "threads", 1, 1024));
  return c;
}

std::string motion_text(const TrainCommand& c) {
  if (!c.track_files.empty())
    return std::to_string(c.track_files.size() - 1) + " track files, the last held out";
  const dynamics::TrainDynamicsJobOptions& j = c.job;
  return std::to_string(4 * j.tracks_per_preset) + " preset motions of " +
         std::to_string(j.frames) + " frames at " +
         std::to_string(static_cast<int>(std::lround(j.frames_per_second))) +
         " fps, 4 held-out motions of another draw";
}

// Prints the stages and the loss of every epoch.
std::function<void(const dynamics::InertialTrainProgress&)> printed_progress(int epochs) {
  return [epochs, last_stage = std::string()](const dynamics::InertialTrainProgress& p) mutable {
    if (p.stage == "training") {
      char line[128];
      std::snprintf(line, sizeof(line), "  epoch %d/%d: loss %.4g\n",
                    static_cast<int>(std::lround(p.fraction * epochs)), epochs, p.loss);
      std::cout << line << std::flush;
    } else if (p.stage != last_stage) {
      std::cout << p.stage << " ...\n" << std::flush;
    }
    last_stage = p.stage;
  };
}

void print_result(const dynamics::TrainDynamicsJobResult& r, const fs::path& out) {
  const dynamics::InertialReport& rep = r.trained.report;
  const dynamics::InertialErrors& e = rep.held_out;
  char line[512];
  std::snprintf(line, sizeof(line),
                "held-out error against the simulator (%zu frames x %zu points): learned mean "
                "%.2f mm, RMS %.2f mm, max %.1f mm; rigid hair mean %.2f mm, RMS %.2f mm, max "
                "%.1f mm\n",
                e.frames, e.points, 1e3 * e.learned_mean_m, 1e3 * e.learned_rms_m,
                1e3 * e.learned_max_m, 1e3 * e.rigid_mean_m, 1e3 * e.rigid_rms_m,
                1e3 * e.rigid_max_m);
  std::cout << line;
  std::snprintf(line, sizeof(line),
                "%zu guides: learned driver %.2f ms per frame, simulator %.2f ms per frame; "
                "%zu steps in %.1f s, final loss %.4g\n",
                r.guides, rep.learned_ms_per_frame, rep.simulator_ms_per_frame, rep.steps,
                rep.training_seconds, rep.final_loss);
  std::cout << line << "wrote " << out.string() << " (" << r.trained.model.parameter_count()
            << " parameters)\n";
}

nlohmann::json train_report(const TrainCommand& c, const NamedSource& src,
                            const dynamics::TrainDynamicsJobResult& r) {
  const dynamics::InertialReport& rep = r.trained.report;
  const dynamics::InertialErrors& e = rep.held_out;
  return {{"source", src.name},
          {"collider", src.source.collider_note},
          {"model", c.out.string()},
          {"guides", r.guides},
          {"training_guides", r.training_guides},
          {"training_tracks", r.training_tracks},
          {"hidden", c.job.train.hidden},
          {"parameters", r.trained.model.parameter_count()},
          {"epochs", c.job.train.epochs},
          {"steps", rep.steps},
          {"final_loss", rep.final_loss},
          {"training_seconds", rep.training_seconds},
          {"held_out_frames", e.frames},
          {"held_out_points", e.points},
          {"learned_mean_error_m", e.learned_mean_m},
          {"learned_rms_error_m", e.learned_rms_m},
          {"learned_max_error_m", e.learned_max_m},
          {"rigid_mean_error_m", e.rigid_mean_m},
          {"rigid_rms_error_m", e.rigid_rms_m},
          {"rigid_max_error_m", e.rigid_max_m},
          {"learned_ms_per_frame", rep.learned_ms_per_frame},
          {"simulator_ms_per_frame", rep.simulator_ms_per_frame}};
}

int train(const TrainCommand& command) {
  TrainCommand c = command;
  std::optional<tbb::global_control> limit;
  if (c.threads)
    limit.emplace(tbb::global_control::max_allowed_parallelism,
                  static_cast<std::size_t>(*c.threads));
  for (const auto& f : c.track_files) {
    anim::PoseTrackFile t = anim::read_pose_track(f);
    for (const auto& w : t.warnings) std::cout << "warning: " << w << "\n";
    c.job.tracks.push_back(std::move(t.track));
  }
  const NamedSource src = c.demo ? demo_animation_source(*c.demo, c.job.train.seed)
                                 : project_animation_source(*c.project);
  const std::size_t guides = std::min(c.job.guide_count, src.source.hair.strand_count());
  std::cout << src.name << ": " << guides << " guides of " << src.source.hair.strand_count()
            << " strands; collides with " << src.source.collider_note << "\ntraining on "
            << motion_text(c) << ", " << std::min(c.job.train.training_guides, guides)
            << " guides simulated\n";
  const dynamics::TrainDynamicsJobResult r = dynamics::run_train_dynamics_job(
      src.source, c.job, nullptr, printed_progress(c.job.train.epochs));
  dynamics::save_inertial_model(c.out, r.trained.model);
  print_result(r, c.out);
  if (c.report) {
    write_file_atomic(*c.report, train_report(c, src, r).dump(2) + "\n");
    std::cout << "wrote " << *c.report << "\n";
  }
  return 0;
}

}  // namespace

const Subcommand& train_dynamics_subcommand() {
  static const dynamics::TrainDynamicsJobOptions kDefaults;
  static const Subcommand command = make_subcommand<TrainCommand>(
      "train-dynamics", kTrainDynamicsSummary, kTrainDynamicsUsage,
      {
          {"project", "P", "train on the first strand set of this project (.ssproj)"},
          {"demo", "STYLE", "train on the demo hairstyle: straight, wavy or curly"},
          {"out", "MODEL", "the model file to write (for simulate --driver learned --model)"},
          {"report", "FILE.json", "write the held-out errors, speeds and training figures as JSON"},
          {"tracks", "N", "training motions per preset (nod, shake, turn, walk)",
           default_text(kDefaults.tracks_per_preset)},
          {"track-files", "A,B,...", "train on these track files instead, the last one held out"},
          {"frames", "N", "frames per preset motion", default_text(kDefaults.frames)},
          {"fps", "F", "frame rate of the preset motions",
           default_text(kDefaults.frames_per_second)},
          {"guides", "G", "guides of the hairstyle, as simulate chooses them",
           default_text(kDefaults.guide_count)},
          {"training-guides", "N", "guides simulated for training data",
           default_text(kDefaults.train.training_guides)},
          {"hidden", "W,W,...", "hidden layer widths", widths_text(kDefaults.train.hidden)},
          {"epochs", "E", "training epochs", default_text(kDefaults.train.epochs)},
          {"batches", "B", "mini-batches per epoch",
           default_text(kDefaults.train.batches_per_epoch)},
          {"batch-size", "N", "point-frames per mini-batch",
           default_text(kDefaults.train.batch_size)},
          {"learning-rate", "LR", "Adam step size", default_text(kDefaults.train.learning_rate)},
          {"seed", "S", "seed of the motions, weights and batches",
           default_text(static_cast<double>(kDefaults.train.seed))},
          {"threads", "T", "worker threads (default: all cores)"},
      },
      0, parse_train, train);
  return command;
}

const std::vector<OptionSpec>& train_dynamics_options() {
  return train_dynamics_subcommand().options;
}

int run_train_dynamics(const std::vector<std::string>& words) {
  return run_subcommand(train_dynamics_subcommand(), words);
}

}  // namespace ss::cli
