#include "app/cli/train_dynamics_command.hpp"

#include "app/cli/simulate_command.hpp"
#include "core/anim/pose_track_io.hpp"
#include "core/dynamics/hair_animation.hpp"
#include "core/dynamics/inertial_training.hpp"
#include "core/io/atomic_file.hpp"

#include <tbb/global_control.h>
#include <nlohmann/json.hpp>

#include <charconv>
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

}  // namespace

const std::vector<OptionSpec>& train_dynamics_options() {
  static const std::vector<OptionSpec> options = {
      {"project", "P", "train on the first strand set of this project (.ssproj)"},
      {"demo", "STYLE", "train on the demo hairstyle: straight, wavy or curly"},
      {"out", "MODEL", "the model file to write (for simulate --driver learned --model)"},
      {"report", "FILE.json", "write the held-out errors, speeds and training figures as JSON"},
      {"tracks", "N", "training motions per preset (nod, shake, turn, walk; default 3)"},
      {"track-files", "A,B,...", "train on these track files instead, the last one held out"},
      {"frames", "N", "frames per preset motion (default 90)"},
      {"fps", "F", "frame rate of the preset motions (default 30)"},
      {"guides", "G", "guides of the hairstyle, as simulate chooses them (default 1000)"},
      {"training-guides", "N", "guides simulated for training data (default 128)"},
      {"hidden", "W,W,...", "hidden layer widths (default 64,64)"},
      {"epochs", "E", "training epochs (default 40)"},
      {"batches", "B", "mini-batches per epoch (default 200)"},
      {"batch-size", "N", "point-frames per mini-batch (default 256)"},
      {"learning-rate", "LR", "Adam step size (default 0.003)"},
      {"seed", "S", "seed of the motions, weights and batches (default 1)"},
      {"threads", "T", "worker threads (default: all cores)"},
      {"help", "", "show this help"}};
  return options;
}

int run_train_dynamics(const std::vector<std::string>& words) {
  std::optional<std::string> project, demo, report, track_files;
  fs::path out;
  std::size_t per_preset = 3, frames = 90, guide_count = 1000;
  double fps = 30;
  std::optional<int> threads;
  dynamics::InertialTrainOptions options;
  try {
    const Args args(words, train_dynamics_options(), 0);
    if (args.has("help")) {
      std::cout << "usage: " << kTrainDynamicsUsage << "\n\n"
                << kTrainDynamicsSummary << "\n\noptions:\n"
                << options_help(train_dynamics_options());
      return 0;
    }
    project = args.get("project");
    demo = args.get("demo");
    check_animation_source_args(project, demo);
    const auto o = args.get("out");
    if (!o) throw UsageError("--out MODEL is required");
    out = *o;
    report = args.get("report");
    track_files = args.get("track-files");
    if (track_files && (args.has("tracks") || args.has("frames") || args.has("fps")))
      throw UsageError("--tracks, --frames and --fps go with preset motions, not --track-files");
    if (track_files) {
      const auto files = split(*track_files, ',');
      if (files.size() < 2)
        throw UsageError("--track-files: give two files or more (the last one is held out)");
      for (const auto& f : files)
        if (!anim::is_pose_track_file(f))
          throw UsageError("--track-files: '" + f + "' is no track file (.json .csv .gltf .glb)");
    }
    if (auto v = args.get("tracks"))
      per_preset = static_cast<std::size_t>(parse_count_in(*v, "tracks", 1, 100));
    if (auto v = args.get("frames"))
      frames = static_cast<std::size_t>(parse_count_in(*v, "frames", 3, 100000));
    if (auto v = args.get("fps")) fps = parse_real_in(*v, "fps", 1, 1000);
    if (auto v = args.get("guides"))
      guide_count = static_cast<std::size_t>(parse_count_in(*v, "guides", 1, 1'000'000));
    if (auto v = args.get("training-guides"))
      options.training_guides =
          static_cast<std::size_t>(parse_count_in(*v, "training-guides", 1, 1'000'000));
    if (auto v = args.get("hidden")) {
      options.hidden.clear();
      for (const auto& w : split(*v, ','))
        options.hidden.push_back(static_cast<int>(parse_count_in(w, "hidden", 1, 4096)));
      if (options.hidden.empty() || options.hidden.size() > 14)
        throw UsageError("--hidden: give 1 to 14 widths");
    }
    if (auto v = args.get("epochs"))
      options.epochs = static_cast<int>(parse_count_in(*v, "epochs", 1, 100000));
    if (auto v = args.get("batches"))
      options.batches_per_epoch =
          static_cast<std::size_t>(parse_count_in(*v, "batches", 1, 1 << 24));
    if (auto v = args.get("batch-size"))
      options.batch_size = static_cast<std::size_t>(parse_count_in(*v, "batch-size", 1, 1 << 20));
    if (auto v = args.get("learning-rate"))
      options.learning_rate = static_cast<float>(parse_real_in(*v, "learning-rate", 1e-7, 1));
    if (auto v = args.get("seed")) options.seed = parse_count_in(*v, "seed", 0, ~0ull);
    if (auto v = args.get("threads"))
      threads = static_cast<int>(parse_count_in(*v, "threads", 1, 1024));
  } catch (const UsageError& e) {
    std::cerr << "strand-studio train-dynamics: " << e.what() << " (see --help)\n";
    return 2;
  }

  try {
    std::optional<tbb::global_control> limit;
    if (threads)
      limit.emplace(tbb::global_control::max_allowed_parallelism,
                    static_cast<std::size_t>(*threads));
    std::vector<PoseTrackData> tracks;
    std::string motion;
    if (track_files) {
      for (const auto& f : split(*track_files, ',')) {
        anim::PoseTrackFile t = anim::read_pose_track(f);
        for (const auto& w : t.warnings) std::cout << "warning: " << w << "\n";
        tracks.push_back(std::move(t.track));
      }
      options.held_out_count = 1;
      motion = std::to_string(tracks.size() - 1) + " track files, the last held out";
    } else {
      tracks = dynamics::make_training_tracks(per_preset, frames, fps, options.seed);
      options.held_out = dynamics::make_training_tracks(1, frames, fps, options.seed + 1000003);
      motion = std::to_string(tracks.size()) + " preset motions of " + std::to_string(frames) +
               " frames at " + std::to_string(static_cast<int>(std::lround(fps))) +
               " fps, 4 held-out motions of another draw";
    }
    const AnimationSource src =
        demo ? demo_animation_source(*demo, options.seed) : project_animation_source(*project);
    dynamics::HairAnimationOptions ho;
    ho.guide_count = guide_count;
    ho.settle_seconds = 0;
    const dynamics::HairAnimation animation(src.hair, src.collider, ho);
    const StrandSetData& guides = animation.follower().guide_rest();
    std::cout << src.name << ": " << guides.strand_count() << " guides of "
              << src.hair.strand_count() << " strands; collides with " << src.collider_note
              << "\ntraining on " << motion << ", "
              << std::min(options.training_guides, guides.strand_count()) << " guides simulated\n";
    std::string last_stage;
    const dynamics::InertialTrainResult result = dynamics::train_inertial_model(
        guides, src.collider, tracks, options, [&](const dynamics::InertialTrainProgress& p) {
          if (p.stage == "training") {
            char line[128];
            std::snprintf(line, sizeof(line), "  epoch %d/%d: loss %.4g\n",
                          static_cast<int>(std::lround(p.fraction * options.epochs)),
                          options.epochs, p.loss);
            std::cout << line << std::flush;
          } else if (p.stage != last_stage) {
            std::cout << p.stage << " ...\n" << std::flush;
          }
          last_stage = p.stage;
          return true;
        });
    dynamics::save_inertial_model(out, result.model);
    const dynamics::InertialReport& r = result.report;
    const dynamics::InertialErrors& e = r.held_out;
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
                  guides.strand_count(), r.learned_ms_per_frame, r.simulator_ms_per_frame, r.steps,
                  r.training_seconds, r.final_loss);
    std::cout << line << "wrote " << out.string() << " (" << result.model.parameter_count()
              << " parameters)\n";
    if (report) {
      const nlohmann::json j = {
          {"source", src.name},
          {"collider", src.collider_note},
          {"model", out.string()},
          {"guides", guides.strand_count()},
          {"training_guides", std::min(options.training_guides, guides.strand_count())},
          {"training_tracks", tracks.size() - (track_files ? 1 : 0)},
          {"hidden", options.hidden},
          {"parameters", result.model.parameter_count()},
          {"epochs", options.epochs},
          {"steps", r.steps},
          {"final_loss", r.final_loss},
          {"training_seconds", r.training_seconds},
          {"held_out_frames", e.frames},
          {"held_out_points", e.points},
          {"learned_mean_error_m", e.learned_mean_m},
          {"learned_rms_error_m", e.learned_rms_m},
          {"learned_max_error_m", e.learned_max_m},
          {"rigid_mean_error_m", e.rigid_mean_m},
          {"rigid_rms_error_m", e.rigid_rms_m},
          {"rigid_max_error_m", e.rigid_max_m},
          {"learned_ms_per_frame", r.learned_ms_per_frame},
          {"simulator_ms_per_frame", r.simulator_ms_per_frame}};
      write_file_atomic(*report, j.dump(2) + "\n");
      std::cout << "wrote " << *report << "\n";
    }
    return 0;
  } catch (const UsageError& e) {
    std::cerr << "strand-studio train-dynamics: " << e.what() << " (see --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "strand-studio train-dynamics: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace ss::cli
