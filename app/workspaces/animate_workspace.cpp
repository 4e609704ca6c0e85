#include "app/workspaces/animate_workspace.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/anim/pose_track_io.hpp"
#include "core/dynamics/animation_source.hpp"
#include "core/dynamics/simulate_job.hpp"
#include "core/dynamics/train_dynamics_job.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/scene_export.hpp"
#include "core/io/strand_file.hpp"

namespace ss {

namespace {

std::size_t strand_bytes(const StrandSetData& s) {
  return static_cast<std::size_t>(s.positions.size()) * sizeof(float) +
         static_cast<std::size_t>(s.root_normals.size()) * sizeof(float);
}

// The head pose applied on top of a node's own placement: world' = pose * world.
Transform moved_by(const anim::RigidPose& pose, const Transform& local) {
  Transform out = local;
  out.rotation = (pose.rotation * local.rotation).normalized();
  out.translation = pose.rotation * local.translation + pose.translation;
  return out;
}

// Bakes the strand set `hair` of `scene` under `track` (the same job as `strand-studio
// simulate`) into a cache holding every frame's pose and guides and as many full frames as
// `budget` bytes hold.
std::shared_ptr<AnimationCache> bake_cache(const Scene& scene, NodeId hair,
                                           std::shared_ptr<const StrandSetData> rest,
                                           const PoseTrackData& track,
                                           const std::string& track_name,
                                           const dynamics::HairAnimationOptions& options,
                                           std::size_t budget, JobProgress& progress) {
  progress.set_status("building the collider");
  const dynamics::AnimationSource src = dynamics::animation_source(scene, hair);
  auto cache = std::make_shared<AnimationCache>();
  cache->hair_node = hair;
  cache->rest = std::move(rest);
  cache->head_meshes = src.head_meshes;
  cache->frames_per_second = track.frames_per_second;
  cache->budget_bytes = budget;
  cache->warnings = src.notes;
  const std::size_t frames = track.frame_count(), frame_bytes = strand_bytes(src.hair);
  cache->poses.reserve(frames);
  cache->guides.reserve(frames);
  cache->frames.reserve(frames);
  std::vector<std::uint32_t> guides;
  dynamics::SimulateJobOptions job;
  job.animation = options;
  const dynamics::SimulateJobResult result = dynamics::run_simulate_job(
      src, track, job, &progress, [&](std::size_t f, const dynamics::HairAnimation& a) {
        if (f == 0) {
          cache->guide_offsets = a.follower().guide_rest().offsets;
          cache->guide_strands = a.follower().guides();
        }
        cache->poses.push_back(a.pose());
        cache->guides.push_back(a.guide_positions());
        const bool fits = cache->cached_bytes + frame_bytes <= budget;
        cache->frames.push_back(fits ? std::make_shared<const StrandSetData>(a.strands())
                                     : nullptr);
        if (fits) cache->cached_bytes += frame_bytes, ++cache->cached_frames;
      });
  cache->setup_ms = result.setup_ms;
  cache->mean_times = result.mean_times;
  cache->ms_per_frame = result.mean_times.total_ms();
  cache->measures = result.measures;
  if (cache->cached_frames < frames)
    cache->follower = std::make_shared<dynamics::StrandFollower>(src.hair, cache->guide_strands,
                                                                 options.follow, src.collider);
  for (const std::string& w : result.warnings) cache->warnings.push_back(w);
  cache->source_note = std::to_string(src.hair.strand_count()) + " strands, " +
                       std::to_string(result.guides) + " guides, " + track_name +
                       "; collides with " + src.collider_note;
  return cache;
}

}  // namespace

ViewSettings AnimateWorkspace::view_defaults() {
  ViewSettings s;
  s.show_cameras = false;
  s.show_guides = false;
  s.strand_color = StrandColorMode::RootToTip;
  return s;
}

AnimateWorkspace::AnimateWorkspace(WorkspaceHost& host) : host_(host) {}

bool AnimateWorkspace::busy() const {
  return state_.baking || state_.exporting || state_.training ||
         (state_.playing && host_.workspace() == Workspace::Animate);
}

void AnimateWorkspace::on_scene_replaced() {
  state_.cache.reset();
  state_.display.reset();
  state_.shown_strands.reset();
  state_.shown_frame = -1;
  state_.playing = false;
  state_.baking = state_.exporting = state_.training = false;
  state_.frame = 0;
  state_.trail_guides.clear();
  state_.use_scene_track = false;
  ++state_.display_version;
}

std::vector<NodeId> AnimateWorkspace::referenced_nodes() const {
  std::vector<NodeId> ids;
  if (!state_.cache) return ids;
  ids.push_back(state_.cache->hair_node);
  ids.insert(ids.end(), state_.cache->head_meshes.begin(), state_.cache->head_meshes.end());
  return ids;
}

void AnimateWorkspace::on_job_finished(const JobOutcome& outcome) {
  if (outcome.id == bake_job_) state_.baking = false;
  if (outcome.id == export_job_) state_.exporting = false;
  if (outcome.id == train_job_) state_.training = false;
}

void AnimateWorkspace::tick(double now, bool active) {
  update_animation(now, active);
}

AnimatePanelContext AnimateWorkspace::panel_context() {
  return {host_.scene(), host_.jobs(), host_.file_dialog(), state_, *this};
}

void AnimateWorkspace::draw_panel(const Rect& rect) {
  AnimatePanelContext ctx = panel_context();
  draw_animate_view(ctx, rect);
}

void AnimateWorkspace::draw_viewport_overlay(const ViewportFrame& frame) {
  AnimatePanelContext ctx = panel_context();
  draw_animate_overlay(ctx, frame.camera, frame.origin);
}

nlohmann::json AnimateWorkspace::save_state() const {
  const anim::MotionPresetParams& p = state_.preset;
  return {{"version", 1},
          {"preset", anim::motion_preset_name(p.preset)},
          {"amplitude", p.amplitude},
          {"frequency", p.frequency},
          {"frames", p.frames},
          {"use_scene_track", state_.use_scene_track},
          {"guides", state_.options.guide_count},
          {"substeps", state_.options.dynamics.substeps},
          {"budget_mib", state_.budget_mib},
          {"loop", state_.loop},
          {"trails", state_.show_trails}};
}

void AnimateWorkspace::load_state(const nlohmann::json& j) {
  if (j.value("version", 0) != 1) throw std::runtime_error("unknown version");
  anim::MotionPreset preset;
  if (!anim::parse_motion_preset(j.at("preset").get<std::string>(), &preset))
    throw std::runtime_error("unknown motion preset");
  anim::MotionPresetParams p = anim::motion_preset_params(preset);
  const double amplitude = j.at("amplitude").get<double>();
  const double frequency = j.at("frequency").get<double>();
  const auto frames = j.at("frames").get<std::size_t>();
  const auto guides = j.at("guides").get<std::size_t>();
  const int substeps = j.at("substeps").get<int>();
  const int budget = j.at("budget_mib").get<int>();
  if (!std::isfinite(amplitude) || amplitude < 0 || amplitude > 10 || !std::isfinite(frequency) ||
      frequency < 0 || frequency > 100 || frames < 1 || frames > 100000 || guides < 1 ||
      guides > 1000000 || substeps < 1 || substeps > 64 || budget < 0 || budget > (1 << 20))
    throw std::runtime_error("options out of range");
  p.amplitude = static_cast<float>(amplitude);
  p.frequency = static_cast<float>(frequency);
  p.frames = frames;
  state_.preset = p;
  state_.use_scene_track = j.at("use_scene_track").get<bool>();
  state_.options.guide_count = guides;
  state_.options.dynamics.substeps = substeps;
  state_.budget_mib = budget;
  state_.loop = j.at("loop").get<bool>();
  state_.show_trails = j.at("trails").get<bool>();
}

void AnimateWorkspace::reset_state() {
  const AnimateViewState defaults;
  state_.preset = defaults.preset;
  state_.use_scene_track = defaults.use_scene_track;
  state_.options.guide_count = defaults.options.guide_count;
  state_.options.dynamics.substeps = defaults.options.dynamics.substeps;
  state_.budget_mib = defaults.budget_mib;
  state_.loop = defaults.loop;
  state_.show_trails = defaults.show_trails;
}

PoseTrackData AnimateWorkspace::animation_track(std::string* error) const {
  if (state_.use_scene_track) {
    const Node* t = host_.scene().first_of_kind(NodeKind::PoseTrack);
    const auto d = t ? t->as<PoseTrackData>() : nullptr;
    if (!d || d->frame_count() == 0) {
      if (error) *error = "the scene has no pose track with frames (import one, or use a preset)";
      return {};
    }
    return *d;
  }
  return anim::make_motion_track(state_.preset);
}

void AnimateWorkspace::bake_animation() {
  if (state_.baking) return;
  std::string error;
  PoseTrackData track = animation_track(&error);
  if (!error.empty()) {
    post(Message::Warning, "Bake: " + error);
    return;
  }
  const NodeId hair = dynamics::pick_animated_strands(host_.scene());
  if (!hair) {
    post(Message::Warning, "Bake: the scene has no strand set with strands to animate");
    return;
  }
  auto snapshot = std::make_shared<Scene>(host_.scene());
  snapshot->set_observer(nullptr);
  const auto rest = host_.scene().find(hair)->as<StrandSetData>();
  const dynamics::HairAnimationOptions options = state_.options;
  const std::size_t budget = static_cast<std::size_t>(std::max(0, state_.budget_mib)) << 20;
  const std::string track_name = state_.use_scene_track
                                     ? std::string("the scene's pose track")
                                     : std::string(anim::motion_preset_name(state_.preset.preset));
  state_.baking = true;
  state_.playing = false;
  bake_job_ = host_.jobs().submit(
      "Bake animation",
      [this, snapshot, hair, rest, track, options, budget,
       track_name](JobProgress& progress) -> JobCompletion {
        auto cache =
            bake_cache(*snapshot, hair, rest, track, track_name, options, budget, progress);
        return [this, cache] {
          state_.baking = false;
          state_.cache = cache;
          state_.stale = false;
          state_.shown_frame = -1;
          state_.frame = std::min(state_.frame, static_cast<double>(cache->frame_count() - 1));
          for (const std::string& w : cache->warnings) post(Message::Warning, "Bake: " + w);
          char text[200];
          std::snprintf(text, sizeof(text),
                        "Baked %zu frames: %.2f ms per frame, %zu held in full (%.0f MiB)",
                        cache->frame_count(), cache->ms_per_frame, cache->cached_frames,
                        static_cast<double>(cache->cached_bytes) / (1 << 20));
          post(Message::Info, text);
        };
      });
}

std::shared_ptr<const StrandSetData> AnimateWorkspace::animation_frame(const AnimationCache& cache,
                                                                       std::size_t f) {
  if (f >= cache.frame_count()) return nullptr;
  if (cache.frames[f]) return cache.frames[f];
  auto out = std::make_shared<StrandSetData>();
  std::lock_guard<std::mutex> lock(follower_mutex_);
  cache.follower->set_pose(cache.poses[f]);
  cache.follower->update_guides(cache.guides[f]);
  cache.follower->interpolate(*out);
  return out;
}

void AnimateWorkspace::show_animation_frame(double frame) {
  state_.frame = frame;
  update_animation_display();
}

void AnimateWorkspace::update_animation_display() {
  const auto& cache = state_.cache;
  if (!cache || cache->frame_count() == 0) {
    if (state_.display) state_.display.reset(), ++state_.display_version;
    return;
  }
  const Node* hair = host_.scene().find(cache->hair_node);
  state_.stale = !hair || hair->as<StrandSetData>() != cache->rest;
  if (state_.stale) {
    if (state_.display) state_.display.reset(), ++state_.display_version;
    return;
  }
  const int last = static_cast<int>(cache->frame_count()) - 1;
  const int f = std::clamp(static_cast<int>(std::floor(state_.frame)), 0, last);
  if (f == state_.shown_frame && state_.display &&
      state_.display_scene_version == host_.scene().version())
    return;
  if (f != state_.shown_frame || !state_.shown_strands)
    state_.shown_strands = animation_frame(*cache, static_cast<std::size_t>(f));
  auto display = std::make_shared<Scene>(host_.scene());
  display->set_observer(nullptr);
  display->set_payload(cache->hair_node, state_.shown_strands);
  // The frame is in world coordinates already.
  display->set_transform(cache->hair_node, Transform{});
  display->set_parent(cache->hair_node, 0);
  const anim::RigidPose& pose = cache->poses[static_cast<std::size_t>(f)];
  for (NodeId id : cache->head_meshes)
    if (const Node* n = display->find(id)) display->set_transform(id, moved_by(pose, n->local));
  state_.display = std::move(display);
  state_.shown_frame = f;
  state_.display_scene_version = host_.scene().version();
  ++state_.display_version;
}

void AnimateWorkspace::update_animation(double now, bool active) {
  const auto& cache = state_.cache;
  const bool playing = state_.playing && cache && cache->frame_count() > 0 && active;
  // The clock starts when playback does, so a pause does not jump ahead on resume.
  const double dt = playing && state_.last_tick >= 0 ? now - state_.last_tick : 0.0;
  state_.last_tick = playing ? now : -1.0;
  if (playing) {
    const double fps = state_.playback_fps > 0 ? state_.playback_fps : cache->frames_per_second;
    const double count = static_cast<double>(cache->frame_count());
    state_.frame += std::clamp(dt, 0.0, 0.25) * fps;
    if (state_.frame >= count) {
      if (state_.loop)
        state_.frame = std::fmod(state_.frame, count);
      else
        state_.frame = count - 1, state_.playing = false;
    }
  }
  if (active)
    update_animation_display();
  else if (state_.display)
    state_.display.reset(), ++state_.display_version;
}

void AnimateWorkspace::train_inertial_model() {
  if (state_.training) return;
  if (!dynamics::pick_animated_strands(host_.scene())) {
    post(Message::Warning, "Train: the scene has no strand set with strands to animate");
    return;
  }
  auto snapshot = std::make_shared<Scene>(host_.scene());
  snapshot->set_observer(nullptr);
  const dynamics::HairAnimationOptions options = state_.options;
  dynamics::InertialTrainOptions train = state_.train_options;
  train.dynamics = options.dynamics;
  train.settle_seconds = options.settle_seconds;
  state_.training = true;
  train_job_ = host_.jobs().submit(
      "Train inertial model",
      [this, snapshot, options, train](JobProgress& progress) -> JobCompletion {
        progress.set_status("building the collider");
        const dynamics::AnimationSource src = dynamics::animation_source(*snapshot);
        // The same job as `strand-studio train-dynamics`.
        dynamics::TrainDynamicsJobOptions job;
        job.guide_count = options.guide_count;
        job.train = train;
        dynamics::TrainDynamicsJobResult trained =
            dynamics::run_train_dynamics_job(src, job, &progress);
        auto model =
            std::make_shared<const dynamics::InertialModel>(std::move(trained.trained.model));
        const dynamics::InertialReport report = trained.trained.report;
        const std::string source = "trained on " + std::to_string(trained.training_tracks) +
                                   " simulated motions of " + std::to_string(trained.guides) +
                                   " guides";
        return [this, model, report, source] {
          state_.training = false;
          state_.model = model;
          state_.model_report = report;
          state_.model_source = source;
          state_.options.model = model;
          state_.options.driver = dynamics::GuideDriver::Learned;
          char text[200];
          std::snprintf(text, sizeof(text),
                        "Trained the inertial model: held-out error %.1f mm (rigid hair %.1f mm); "
                        "bake to see it",
                        report.held_out.learned_mean_m * 1e3, report.held_out.rigid_mean_m * 1e3);
          post(Message::Info, text);
        };
      });
}

void AnimateWorkspace::load_inertial_model(const std::filesystem::path& path) {
  try {
    auto model =
        std::make_shared<const dynamics::InertialModel>(dynamics::load_inertial_model(path));
    state_.model = model;
    state_.model_report.reset();
    state_.model_source = path.filename().string();
    state_.options.model = model;
    state_.options.driver = dynamics::GuideDriver::Learned;
    post(Message::Info, "Loaded the inertial model " + path.filename().string());
  } catch (const std::exception& e) {
    post(Message::Error, e.what());
  }
}

void AnimateWorkspace::save_inertial_model(const std::filesystem::path& path) {
  if (!state_.model) {
    post(Message::Warning, "Save model: train or load a model first");
    return;
  }
  try {
    dynamics::save_inertial_model(path, *state_.model);
    post(Message::Info, "Saved the inertial model to " + path.string());
  } catch (const std::exception& e) {
    post(Message::Error, e.what());
  }
}

void AnimateWorkspace::import_pose_track(const std::filesystem::path& path) {
  anim::PoseTrackFile file;
  try {
    file = anim::read_pose_track(path);
  } catch (const std::exception& e) {
    post(Message::Error, e.what());
    return;
  }
  for (const std::string& w : file.warnings) post(Message::Warning, w);
  host_.undo().begin("Import pose track");
  host_.scene().add(path.stem().string(),
                    std::make_shared<const PoseTrackData>(std::move(file.track)));
  host_.undo().commit();
  state_.use_scene_track = true;
  post(Message::Info, "Imported pose track " + path.filename().string() + "; bake to see it");
}

void AnimateWorkspace::export_animation(const std::filesystem::path& path,
                                        const std::string& format) {
  const auto cache = state_.cache;
  if (!cache || state_.stale) {
    post(Message::Warning, "Export: bake the animation first");
    return;
  }
  if (state_.exporting) return;
  if (format != "hair" && format != "ply" && format != "scene" && format != "scene-all") {
    post(Message::Error, "Export: unknown format '" + format + "' (hair, ply, scene or scene-all)");
    return;
  }
  state_.exporting = true;
  if (format == "scene" || format == "scene-all")
    export_scene_animation(path, cache, format == "scene-all");
  else
    export_frame_files(path, cache, format);
}

void AnimateWorkspace::export_scene_animation(const std::filesystem::path& path,
                                              std::shared_ptr<const AnimationCache> cache,
                                              bool all) {
  auto snapshot = std::make_shared<Scene>(host_.scene());
  snapshot->set_observer(nullptr);
  export_job_ = host_.jobs().submit(
      "Export animation",
      [this, cache, path, snapshot, all](JobProgress& progress) -> JobCompletion {
        BakedAnimation a;
        a.frames_per_second = cache->frames_per_second;
        a.rigid_nodes = cache->head_meshes;
        a.replaces = cache->hair_node;
        a.strands_name = all ? "Hair" : "Guides";
        const std::size_t n = cache->frame_count();
        // Guide colours from the rest groom, so the flipbook looks like the hair it drives.
        PointMatrix guide_colors;
        if (!all && cache->rest->colors.rows() == cache->rest->positions.rows()) {
          guide_colors.resize(cache->guide_offsets.back(), 3);
          for (std::size_t g = 0; g + 1 < cache->guide_offsets.size(); ++g) {
            const std::uint32_t from = cache->rest->offsets[cache->guide_strands[g]];
            const std::uint32_t count = cache->guide_offsets[g + 1] - cache->guide_offsets[g];
            guide_colors.middleRows(cache->guide_offsets[g], count) =
                cache->rest->colors.middleRows(from, count);
          }
        }
        for (std::size_t f = 0; f < n; ++f) {
          if (progress.cancelled()) throw std::runtime_error("cancelled");
          const anim::RigidPose& pose = cache->poses[f];
          a.rotations.push_back(pose.rotation);
          a.translations.push_back(pose.translation);
          if (all) {
            a.strand_frames.push_back(animation_frame(*cache, f));
          } else {
            auto guides = std::make_shared<StrandSetData>();
            guides->offsets = cache->guide_offsets;
            guides->positions.resize(cache->guides[f].rows(), 3);
            const Eigen::Matrix3f r = pose.matrix();
            for (Eigen::Index i = 0; i < guides->positions.rows(); ++i)
              guides->positions.row(i) =
                  (r * cache->guides[f].row(i).transpose() + pose.translation).transpose();
            guides->colors = guide_colors;
            a.strand_frames.push_back(std::move(guides));
          }
          progress.set_fraction(0.5 * static_cast<double>(f + 1) / static_cast<double>(n));
        }
        progress.set_status("writing");
        SceneExportOptions options;
        options.guides = false;
        options.cameras = false;
        const ExportSummary summary = export_scene(path, *snapshot, options, &a);
        return [this, path, summary] {
          state_.exporting = false;
          post(Message::Info, "Exported " + std::to_string(summary.animated_frames) +
                                  " animated frames to " + path.string());
        };
      });
}

void AnimateWorkspace::export_frame_files(const std::filesystem::path& path,
                                          std::shared_ptr<const AnimationCache> cache,
                                          const std::string& format) {
  export_job_ = host_.jobs().submit(
      "Export animation", [this, cache, path, format](JobProgress& progress) -> JobCompletion {
        std::error_code ec;
        std::filesystem::create_directories(path, ec);
        if (!std::filesystem::is_directory(path))
          throw std::runtime_error(path.string() + ": cannot create the folder");
        // Frames beyond the budget are rebuilt through the cache's follower, shared with the
        // UI's playback under follower_mutex_.
        const std::size_t n = cache->frame_count();
        for (std::size_t f = 0; f < n; ++f) {
          if (progress.cancelled()) throw std::runtime_error("cancelled");
          char name[64];
          std::snprintf(name, sizeof(name), "frame_%04zu.%s", f, format.c_str());
          std::shared_ptr<const StrandSetData> strands = cache->frames[f];
          if (!strands) {
            auto s = std::make_shared<StrandSetData>();
            std::lock_guard<std::mutex> lock(follower_mutex_);
            cache->follower->set_pose(cache->poses[f]);
            cache->follower->update_guides(cache->guides[f]);
            cache->follower->interpolate(*s);
            strands = s;
          }
          write_strands(path / name, *strands);
          progress.set_fraction(static_cast<double>(f + 1) / static_cast<double>(n));
        }
        return [this, path, n] {
          state_.exporting = false;
          post(Message::Info, "Exported " + std::to_string(n) + " frames to " + path.string());
        };
      });
}

}  // namespace ss
