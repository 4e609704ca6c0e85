#pragma once
// What every panel sees: the scene, the undo stack, jobs, the engine, and the studio's commands.
// Panels read from here and issue edits or commands; they keep no data of their own beyond view
// state (ViewportState, FileDialogState) that the studio owns on their behalf.
#include "core/anim/motion_presets.hpp"
#include "core/capture/capture_composite.hpp"
#include "core/dynamics/hair_animation.hpp"
#include "core/dynamics/inertial_training.hpp"
#include "core/fit/fit_init.hpp"
#include "core/fit/fit_solver.hpp"
#include "core/geom/hair_volume.hpp"
#include "core/geom/surface_query.hpp"
#include "core/groom/fibre_interpolation.hpp"
#include "core/groom/guide_edit.hpp"
#include "core/jobs/job_runner.hpp"
#include "core/metrics/strand_metrics.hpp"
#include "core/scan/scan_pipeline.hpp"
#include "core/scene/scene.hpp"
#include "core/scene/undo_stack.hpp"
#include "render/engine.hpp"
#include "render/view_camera.hpp"

#include <array>
#include <atomic>
#include <deque>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace ss {

enum class Workspace { Capture, Groom, Fit, Animate, Scan };
// In the order of the workspace bar (and of the digit shortcuts): the order of the work.
constexpr Workspace kWorkspaces[] = {Workspace::Capture, Workspace::Scan, Workspace::Groom,
                                     Workspace::Fit, Workspace::Animate};
constexpr int kWorkspaceCount = 5;
const char* workspace_name(Workspace w);  // "Capture" ...
const char* workspace_id(Workspace w);    // "capture" ...
bool parse_workspace(const std::string& id, Workspace* w);

// View settings each workspace starts from (Capture shows cameras, Groom guides, ...).
ViewSettings default_view_settings(Workspace w);

struct ViewportState {
  OrbitCamera orbit;
  int rig_camera = -1;                     // >= 0: look through that camera of the first rig
  ViewSettings settings[kWorkspaceCount];  // per workspace, indexed by the Workspace value
  float moving_strand_fraction = 0.1f;     // level of detail while the camera moves
  bool camera_moving = false;
  // Key of the picture in the engine's target; the viewport re-renders only when it changes.
  std::uint64_t rendered_key = 0;
  double last_render_ms = 0;
  bool show_help = false;
  // Where the viewport's picture was last drawn, in screen pixels (for input replay and tests).
  float screen_x = 0, screen_y = 0;
  int width = 0, height = 0;
};

// The composed picture of one camera and the planes behind it, made by the studio's job.
struct CapturePicture {
  std::uint64_t key = 0;  // capture_picture_key() of the inputs it was made from
  int camera = -1;
  Image8 picture;  // RGB, the blended layers
  std::shared_ptr<const Image8> photo;
  std::string photo_path;
  std::vector<float> strand_angle;          // empty when no strands were projected
  std::vector<std::uint8_t> mesh_coverage;  // empty when no mesh was projected
  std::vector<float> orientation_error;     // empty without strands and a map
  double mean_error_degrees = std::numeric_limits<double>::quiet_NaN();
  std::size_t error_pixels = 0;
  std::string problem;  // why a layer is missing (unreadable photo, ...), empty when none
};

// What the Capture workspace shows; the studio owns it on the panels' behalf.
struct CaptureViewState {
  bool image_view = false;  // the viewport shows the camera picture instead of the 3D view
  int camera = 0;           // camera of the first rig
  CaptureLayerToggles toggles;
  float zoom = 0.f;                    // screen pixels per image pixel, 0 = fit the viewport
  Eigen::Vector2f centre{-1.f, -1.f};  // image point at the viewport centre, < 0 = image centre
  std::shared_ptr<const CapturePicture> picture;
  std::uint64_t picture_version = 0;  // bumps with every new picture
  bool composing = false;
  bool computing_maps = false;
  std::filesystem::path folder;       // capture folder last opened
  std::vector<std::string> problems;  // reported while opening it
};

enum class GroomTool { Select, Draw, Move, PaintScalp };
const char* groom_tool_name(GroomTool tool);

// What the Groom workspace's tools work with; the studio owns it on the panels' behalf.
struct GroomViewState {
  GroomTool tool = GroomTool::Select;
  int guide = -1, point = -1;  // selected guide of the first guide set, and control point
  float offset = 0.004f;       // metres above the surface a drawn stroke follows
  int points = 32;             // control points of drawn and resampled guides
  int smooth_passes = 3;
  float smooth_strength = 0.5f;
  float cut_fraction = 0.75f;   // of the length kept by Cut
  float extend_length = 0.02f;  // metres added by Extend
  float drag_radius = 6.f;      // control points a drag pulls along
  float brush_radius = 0.015f;  // scalp brush, metres
  bool brush_erase = false;
  bool symmetric = false;  // drawing adds the mirrored guide too
  // Fibres: regenerated by the studio whenever guides or these change (when live).
  bool fibres_live = true;
  int fibre_count = 10000;
  groom::BindingOptions binding;
  groom::FibreOptions fibres;
  std::uint64_t root_seed = 1;
  bool regenerating = false;
  double last_fibre_ms = 0;
  NodeId fibres_node = 0;  // the StrandSet the studio regrows, 0 = none yet
  std::uint64_t fibres_key = 0;
  // Built by "Hair surface": fibres are kept inside it.
  std::shared_ptr<const geom::HairVolume> volume;
  bool building_volume = false;
  // Gesture in progress.
  std::vector<geom::SurfaceHit> stroke;
  std::vector<Eigen::Vector2f> stroke_screen;
  groom::Polyline drag_start;  // the guide as it was when the drag began
  bool dragging = false;
  // Surfaces the tools query, kept in step with the scene by the tools.
  std::shared_ptr<geom::SurfaceQuery> surfaces;
  std::shared_ptr<groom::RegionSurface> scalp;
};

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

// What the Animate workspace plays; the studio owns it on the panels' behalf.
struct AnimateViewState {
  // Track: the preset below, or the scene's first pose track.
  bool use_scene_track = false;
  anim::MotionPresetParams preset = anim::motion_preset_params(anim::MotionPreset::Shake);
  dynamics::HairAnimationOptions options;
  int budget_mib = 1024;  // memory the full frames of the cache may take
  // The learned inertial model (options.driver = Learned uses it), trained in the studio or
  // loaded, with its held-out report.
  std::shared_ptr<const dynamics::InertialModel> model;
  std::optional<dynamics::InertialReport> model_report;
  std::string model_source;  // "trained on ...", or the file it was loaded from
  dynamics::InertialTrainOptions train_options = [] {
    dynamics::InertialTrainOptions t;
    t.held_out_count = 4;  // of the 12 motions (3 per preset)
    return t;
  }();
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

// A strand fit in progress, shared by the fit job (which writes) and the UI (which reads under
// `mutex`); pause and pause_at are read by the job between iterations.
struct FitRun {
  mutable std::mutex mutex;
  int iterations = 0;
  std::vector<fit::FitTerms> history;  // per completed iteration
  std::vector<double> seconds;         // wall time per iteration
  // P/R/F at 2/20, 3/30, 4/40 against the ground truth, with the iteration they were taken at.
  std::vector<std::pair<int, std::vector<PrfScore>>> prf;
  std::shared_ptr<const StrandSetData> initial;  // the initialisation (snapshot 0)
  std::shared_ptr<const StrandSetData> latest;   // strands of the latest snapshot
  int latest_iteration = 0;
  std::uint64_t latest_version = 0;  // bumps with every snapshot
  Image8 error_image;  // orientation error of a snapshot in view error_view (heat, RGB)
  std::uint64_t error_version = 0;
  int error_view = 0;
  double error_mean_degrees = 0;
  std::string status;
  std::atomic<bool> paused{false};
  std::atomic<int> pause_at{-1};  // the job pauses itself after this iteration (-1: never)
  std::atomic<int> error_view_request{0};
  std::atomic<bool> at_pause{false};  // the job is waiting in a pause
};

// What the Fit workspace runs and shows; the studio owns it on the panels' behalf.
struct FitViewState {
  fit::FitOptions options = [] {
    fit::FitOptions o;
    o.iterations = 200;
    o.snapshot_every = 5;
    return o;
  }();
  bool grow = false;  // initialisation: grown along the maps, else the generic groom
  fit::InitOptions init = [] {
    fit::InitOptions o;
    o.strands = 2000;
    return o;
  }();
  int error_view = 0;
  std::shared_ptr<FitRun> run;
  bool running = false;
  bool preparing = false;  // reading the capture and building the problem
  bool show_before = false;
  bool show_error_image = true;  // inset in the viewport
  NodeId fit_node = 0;           // the "Fit" strand set the run updates
  std::shared_ptr<const StrandSetData> initial;
  std::uint64_t shown_version = 0;
  std::uint64_t error_texture_version = 0;
  bool has_ground_truth = false;
};

// A scan running as a job: what the Scan workspace shows while it runs, and its result.
struct ScanRun {
  mutable std::mutex mutex;
  std::string stage;  // "average", "register", ... (core/scan/scan_pipeline.hpp)
  double stage_fraction = 0;
  std::vector<double> eps_cm;  // ε before refinement, then after each iteration
  std::shared_ptr<const scan::ScanResult> result;
  std::uint64_t version = 0;  // bumps with every change above
};

// What the Scan workspace runs and shows; the studio owns it on the panels' behalf.
struct ScanViewState {
  std::filesystem::path folder;  // the time-of-flight capture (docs/scan-format.md)
  int views = 0, frames = 0;     // of the capture, once read
  bool has_truth = false;
  scan::ScanOptions options;
  std::shared_ptr<ScanRun> run;
  bool running = false;
  bool show_refined = true;  // the views after refinement, else as rigidly registered
  bool show_views = true;    // the per-view average meshes, else only the final mesh
  bool show_hair = true;     // hair region marked (label colours)
  std::shared_ptr<const scan::ScanResult> result;  // of the last finished scan
  // Per view of the result, its mesh and place as registered and as refined (output frame);
  // null meshes for views left out.
  std::vector<std::shared_ptr<const MeshData>> registered_meshes, refined_meshes;
  std::vector<Transform> registered_places, refined_places;
  NodeId group_node = 0;           // "Scan" group: the views and the mesh
  std::vector<NodeId> view_nodes;  // per view, 0 when left out
  NodeId mesh_node = 0;
  bool shown_refined = true;  // what the view nodes show now
};

struct FileDialogState {
  bool open = false;
  bool saving = false;
  std::string title;
  std::string extension;     // ".ssproj"
  bool pick_folder = false;  // accept a folder (the current one) instead of a file
  std::filesystem::path directory;
  std::string file_name;
  std::string error;
  std::function<void(const std::filesystem::path&)> on_accept;
};

struct Message {
  enum Level { Info, Warning, Error } level = Info;
  std::string text;
};

// Commands panels may ask of the studio; the studio performs them (possibly as jobs).
class StudioCommands {
 public:
  virtual ~StudioCommands() = default;
  virtual void new_scene() = 0;
  virtual void load_demo(const std::string& preset) = 0;
  virtual void open_project(const std::filesystem::path& path) = 0;
  virtual void save_project(const std::filesystem::path& path) = 0;
  // Writes the visible meshes, strands, guides and cameras as glTF (.glb or .gltf), as a job.
  virtual void export_gltf(const std::filesystem::path& path) = 0;
  // Adds the "Fibres" strand set grown from the first guide set (hiding other strands); from
  // then on the studio regrows it after every guide edit while fibres are live.
  virtual void generate_fibres() = 0;
  // Builds the hair volume of the visible strands around the scalp mesh, as a job, and adds its
  // closed outer surface as the "Hair surface" mesh guides are drawn on.
  virtual void build_hair_surface() = 0;
  // Bakes the animated strand set under the Animate workspace's track, as a job with progress.
  virtual void bake_animation() = 0;
  // Writes the baked frames to the folder `path` as frame_0000.hair ... (format "hair") or .ply
  // ("ply"), or to the glTF file `path` with the head motion animated and the guides ("gltf") or
  // every strand ("gltf-all") as one node per frame, as a job.
  virtual void export_animation(const std::filesystem::path& path, const std::string& format) = 0;
  // Fits strands to the open capture folder's maps, masks and hull as a job (Fit workspace):
  // start (or restart), pause and resume, cancel.
  virtual void start_fit() = 0;
  virtual void set_fit_paused(bool paused) = 0;
  virtual void cancel_fit() = 0;
  // Trains the learned inertial model on simulator sequences of the animated hairstyle (motion
  // presets of varied amplitude and frequency), as a job; loads or saves its weights.
  virtual void train_inertial_model() = 0;
  virtual void load_inertial_model(const std::filesystem::path& path) = 0;
  virtual void save_inertial_model(const std::filesystem::path& path) = 0;
  // Adds a pose track read from JSON, CSV or glTF to the scene (one undo step).
  virtual void import_pose_track(const std::filesystem::path& path) = 0;
  // Replaces the scene with a capture folder (docs/capture-folder.md), as a job.
  virtual void open_capture(const std::filesystem::path& folder) = 0;
  // Computes orientation maps for every camera with a photograph, as a job; replaces existing
  // maps in one undo step.
  virtual void compute_orientation_maps() = 0;
  // Reads a time-of-flight capture folder's layout for the Scan workspace (not the frames).
  virtual void open_scan_capture(const std::filesystem::path& folder) = 0;
  // Runs the scan of the open time-of-flight capture as a job (progress, cancel); its views
  // and mesh go to the scene in one undo step.
  virtual void start_scan() = 0;
  virtual void cancel_scan() = 0;
  // Shows the scan's views as registered or as refined (a view setting, not an edit).
  virtual void show_scan_refined(bool refined) = 0;
  // Makes the scan mesh the surface guides are drawn on: the other meshes are hidden and the
  // Groom workspace opens (one undo step).
  virtual void send_scan_to_groom() = 0;
  virtual const std::filesystem::path& project_path() const = 0;
  virtual void request_quit() = 0;
  virtual void frame_selection() = 0;
  virtual void frame_all() = 0;
  virtual void delete_selection() = 0;
  virtual void post(Message::Level level, std::string text) = 0;
};

// Native key indices (ImGuiIO::KeysDown) of the keys the studio binds beyond ImGui's own named
// keys; the platform layer fills them, -1 means unbound (headless).
struct KeyBindings {
  int f = -1, f1 = -1, n = -1, o = -1, s = -1, q = -1;
  int b = -1, d = -1, g = -1, m = -1, r = -1, w = -1, x = -1;  // groom tools and edits
  int keypad1 = -1, keypad3 = -1, keypad7 = -1;
  int digit1 = -1;  // digits 1..5 are consecutive from here
};
// Pressed this frame; false for unbound keys.
bool key_pressed(int native_key);

struct StudioContext {
  Scene& scene;
  UndoStack& undo;
  JobRunner& jobs;
  RenderEngine& engine;
  StudioCommands& commands;
  Workspace& workspace;
  ViewportState& viewport;
  FileDialogState& file_dialog;
  CaptureViewState& capture;
  GroomViewState& groom;
  AnimateViewState& animate;
  FitViewState& fit;
  ScanViewState& scan;
  const std::deque<Message>& messages;
  const KeyBindings& keys;
};

}  // namespace ss
