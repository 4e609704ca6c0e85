#pragma once
// What the studio's shell panels (menu, workspace bar, outliner, inspector, viewport, status bar,
// file dialog, help) see: the scene, the undo stack, jobs, the engine, the studio's commands and
// the workspace modules. Each workspace's own panel gets a narrower context of its own
// (panels/*_panel.hpp).
#include "core/io/export_options.hpp"
#include "core/io/scene_import.hpp"
#include "core/jobs/job_runner.hpp"
#include "core/scene/scene.hpp"
#include "core/scene/undo_stack.hpp"
#include "panels/shortcuts.hpp"
#include "render/engine.hpp"
#include "render/view_camera.hpp"

#include <deque>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace ss {

// The workspaces, by the index their view settings are stored at. Names, order and modules come
// from the registry (app/workspace_registry.hpp).
enum class Workspace { Capture, Groom, Fit, Animate, Scan };
constexpr int kWorkspaceCount = 5;

class WorkspaceModule;

// The viewport's transform gizmo: which handles it shows and the drag in progress.
enum class GizmoMode { Move, Rotate, Scale };
struct GizmoState {
  GizmoMode mode = GizmoMode::Move;
  bool snap = false;  // 1 cm, 15 degrees, 0.1 of scale (Ctrl while dragging does the same)
  // The handle under the mouse or being dragged: 0..2 the x, y, z axis, 3 the centre (moves in
  // the view plane; scales uniformly), -1 none.
  int hot = -1;
  bool dragging = false;
  NodeId node = 0;
  Transform start;                                  // the node's transform when the drag began
  Eigen::Vector3f pivot = Eigen::Vector3f::Zero();  // world origin of the node
  float start_x = 0, start_y = 0;                   // mouse at the start, viewport pixels
};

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
  bool hovered = false;  // the mouse was over the viewport last frame (its shortcuts apply)
  GizmoState gizmo;
};

struct FileDialogState {
  bool open = false;
  bool saving = false;
  std::string title;
  std::string extension;  // ".ssproj"
  // Instead of `extension`: any of these (lower case, compared without regard to case).
  std::vector<std::string> extensions;
  bool pick_folder = false;  // accept a folder (the current one) instead of a file
  std::filesystem::path directory;
  std::string file_name;
  std::string error;
  std::function<void(const std::filesystem::path&)> on_accept;
};

// File > Import and files dropped on the window: the preview of the file being imported and the
// user's choices, drawn by draw_import_dialog.
struct ImportDialogState {
  enum Units { GuessedUnits, Metres, Centimetres, Millimetres, CustomScale };
  enum Up { GuessedUp, YUp, ZUp };
  bool open = false;
  ImportPreview preview;
  ImportKind as = ImportKind::Mesh;
  Units units = GuessedUnits;
  float custom_scale = 1.f;  // file units to metres, with CustomScale
  Up up = GuessedUp;
  NodeId bind_mesh = 0;                       // guides: the mesh node to bind to, 0 = the nearest
  std::deque<std::filesystem::path> waiting;  // files still to preview (a drop of several)
  bool inspecting = false;                    // a preview is being read (a job)

  // The dialog set up for a fresh preview: its detected kind, the guessed units and axis.
  void show(ImportPreview p);
  // The load options the choices stand for (bind_to is filled by the studio).
  ImportOptions options() const;
};

struct Message {
  enum Level { Info, Warning, Error } level = Info;
  std::string text;
};

// What a panel posts to the status bar and asks of the studio's message log.
class MessageSink {
 public:
  virtual ~MessageSink() = default;
  virtual void post(Message::Level level, std::string text) = 0;
};

// Commands the shell panels may ask of the studio; the studio performs them (possibly as jobs).
// Each workspace's commands are its module's (panels/*_panel.hpp).
class StudioCommands : public MessageSink {
 public:
  virtual void new_scene() = 0;
  virtual void load_demo(const std::string& preset) = 0;
  virtual void open_project(const std::filesystem::path& path) = 0;
  virtual void save_project(const std::filesystem::path& path) = 0;
  // Replaces the scene with a capture folder (docs/capture-folder.md), as a job.
  virtual void open_capture(const std::filesystem::path& folder) = 0;
  // Previews the files one after the other (each read as a job) in the import dialog; File >
  // Import and files dropped on the window both come here.
  virtual void request_import(std::vector<std::filesystem::path> paths) = 0;
  // Loads `path` as a job and adds it to the scene as one undo step; guides bind to mesh node
  // `bind_mesh`, or with 0 to the mesh nearest their roots. A failure changes nothing and posts
  // the error.
  virtual void import_file(const std::filesystem::path& path, const ImportOptions& options,
                           NodeId bind_mesh = 0) = 0;
  // Writes the visible meshes, strands, guides and cameras to `path` (.glb, .gltf or .usda) for
  // the tool of `preset` (export_scene), as a job.
  virtual void export_scene(const std::filesystem::path& path, const ExportPreset& preset) = 0;
  virtual const std::filesystem::path& project_path() const = 0;
  virtual void request_quit() = 0;
  virtual void frame_selection() = 0;
  virtual void frame_all() = 0;
  virtual void delete_selection() = 0;
  virtual void set_workspace(Workspace w) = 0;
  // Text and widget sizes (high-DPI screens), 0.5 .. 3, kept in the settings.
  virtual float ui_scale() const = 0;
  virtual void set_ui_scale(float scale) = 0;
};

struct StudioContext {
  Scene& scene;
  UndoStack& undo;
  JobRunner& jobs;
  RenderEngine& engine;
  StudioCommands& commands;
  Workspace workspace;  // the active one; switch through commands.set_workspace
  // The workspace modules in the order of the workspace bar, and the active one.
  const std::vector<WorkspaceModule*>& workspaces;
  WorkspaceModule& active;
  ViewportState& viewport;
  FileDialogState& file_dialog;
  ImportDialogState& import_dialog;
  const std::deque<Message>& messages;
  const KeyBindings& keys;
  // The studio's own shortcuts (file, edit, view), for the help overlay.
  const std::vector<Shortcut>& shortcuts;
};

}  // namespace ss
