#pragma once
// The Animate workspace's panel and motion trails: what they show and what they ask for.
#include "core/anim/motion_presets.hpp"
#include "core/dynamics/hair_animation.hpp"
#include "core/dynamics/inertial_training.hpp"
#include "core/dynamics/simulate_job.hpp"
#include "core/dynamics/train_dynamics_job.hpp"
#include "core/jobs/job_runner.hpp"
#include "core/scene/scene.hpp"
#include "panels/workspace_module.hpp"
#include "render/view_camera.hpp"

#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace ss {

// A baked animation: per frame the head pose and the simulated guides (head coordinates), and
// the full strands of as many frames as the memory budget holds; the other frames are derived
// again from their guides by `follower` when shown.
struct AnimationCache {
  NodeId hair_node = 0;                       // the strand set animated
  std::shared_ptr<const StrandSetData> rest;  // its payload when baked (stale when it changes)
  std::vector<NodeId> head_meshes;            // meshes carried by the head pose
  double frames_per_second = 30.0;
  std::vector<anim::RigidPose> poses;
  std::vector<PointMatrix> guides;           // GuideSimulator::positions()
  std::vector<std::uint32_t> guide_offsets;  // strand offsets of the rows of `guides`
  std::vector<std::uint32_t> guide_strands;  // strand of the animated set each guide is
  std::vector<std::shared_ptr<const StrandSetData>> frames;  // null beyond the budget
  std::shared_ptr<dynamics::StrandFollower> follower;        // rebuilds frames beyond the budget
  std::size_t budget_bytes = 0, cached_bytes = 0;
  std::size_t cached_frames = 0;  // frames held in full
  double ms_per_frame = 0, setup_ms = 0;
  dynamics::StageTimes mean_times;
  dynamics::FrameMeasures measures;  // worst over the bake
  std::string source_note;           // what was animated, what it collides with, the track
  std::vector<std::string> warnings;

  std::size_t frame_count() const { return poses.size(); }
};

// What the Animate workspace plays; the Animate module owns it.
struct AnimateViewState {
  // Track: the preset below, or the scene's first pose track.
  bool use_scene_track = false;
  anim::MotionPresetParams preset = anim::motion_preset_params(anim::MotionPreset::Shake);
  // The bake's options: the simulate job's defaults (every strand collides with the body).
  dynamics::HairAnimationOptions options = dynamics::SimulateJobOptions{}.animation;
  int budget_mib = 1024;  // memory the full frames of the cache may take
  // The learned inertial model (options.driver = Learned uses it), trained in the studio or
  // loaded, with its held-out report.
  std::shared_ptr<const dynamics::InertialModel> model;
  std::optional<dynamics::InertialReport> model_report;
  std::string model_source;  // "trained on ...", or the file it was loaded from
  dynamics::InertialTrainOptions train_options = dynamics::TrainDynamicsJobOptions{}.train;
  bool training = false;
  std::shared_ptr<const AnimationCache> cache;
  bool baking = false;
  bool stale = false;  // the hairstyle or the track changed since the bake
  // Playback.
  bool playing = false, loop = true;
  float playback_fps = 0.f;  // 0: the track's rate
  double frame = 0;          // current (fractional while playing)
  double last_tick = -1;
  int shown_frame = -1;
  // The scene as drawn at shown_frame: the animated strands and the moved head meshes, same node
  // ids as the scene, so the engine keeps its uploads of everything else.
  std::shared_ptr<const Scene> display;
  std::shared_ptr<const StrandSetData> shown_strands;
  std::uint64_t display_version = 0;
  std::uint64_t display_scene_version = 0;
  // Motion trails: tips of these guides (indices into the cache's guides) over past frames.
  bool show_trails = true;
  std::vector<int> trail_guides;
  int trail_frames = 30;
  int trail_pick = 0;  // the guide index typed in the trails row
  bool exporting = false;
};

// What the Animate panel asks of its module.
class AnimateCommands : public MessageSink {
 public:
  // Bakes the animated strand set under the workspace's track, as a job with progress.
  virtual void bake_animation() = 0;
  // Writes the baked frames to the folder `path` as frame_0000.hair ... (format "hair") or .ply
  // ("ply"), or to the scene file `path` (.glb, .gltf or .usda: export_scene) with the head motion
  // animated and the guides ("scene") or every strand ("scene-all") per frame, as a job.
  virtual void export_animation(const std::filesystem::path& path, const std::string& format) = 0;
  // Trains the learned inertial model on simulator sequences of the animated hairstyle (motion
  // presets of varied amplitude and frequency), as a job; loads or saves its weights.
  virtual void train_inertial_model() = 0;
  virtual void load_inertial_model(const std::filesystem::path& path) = 0;
  virtual void save_inertial_model(const std::filesystem::path& path) = 0;
  // Adds a pose track read from JSON, CSV or glTF to the scene (one undo step).
  virtual void import_pose_track(const std::filesystem::path& path) = 0;
};

struct AnimatePanelContext {
  Scene& scene;
  JobRunner& jobs;
  FileDialogState& file_dialog;
  AnimateViewState& animate;
  AnimateCommands& commands;
};

void draw_animate_view(AnimatePanelContext& ctx, const Rect& rect);
// Motion trails of the trailed guides over the viewport picture.
void draw_animate_overlay(AnimatePanelContext& ctx, const ViewCamera& camera, ImVec2 origin);

}  // namespace ss
