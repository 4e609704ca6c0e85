#pragma once
// What every panel sees: the scene, the undo stack, jobs, the engine, and the studio's commands.
// Panels read from here and issue edits or commands; they keep no data of their own beyond view
// state (ViewportState, FileDialogState) that the studio owns on their behalf.
#include "core/jobs/job_runner.hpp"
#include "core/scene/scene.hpp"
#include "core/scene/undo_stack.hpp"
#include "render/engine.hpp"
#include "render/view_camera.hpp"

#include <deque>
#include <filesystem>
#include <functional>
#include <string>

namespace ss {

enum class Workspace { Capture, Groom, Fit, Animate };
constexpr Workspace kWorkspaces[] = {Workspace::Capture, Workspace::Groom, Workspace::Fit,
                                     Workspace::Animate};
const char* workspace_name(Workspace w);  // "Capture" ...
const char* workspace_id(Workspace w);    // "capture" ...
bool parse_workspace(const std::string& id, Workspace* w);

// View settings each workspace starts from (Capture shows cameras, Groom guides, ...).
ViewSettings default_view_settings(Workspace w);

struct ViewportState {
  OrbitCamera orbit;
  int rig_camera = -1;                  // >= 0: look through that camera of the first rig
  ViewSettings settings[4];             // per workspace
  float moving_strand_fraction = 0.1f;  // level of detail while the camera moves
  bool camera_moving = false;
  // Key of the picture in the engine's target; the viewport re-renders only when it changes.
  std::uint64_t rendered_key = 0;
  double last_render_ms = 0;
  bool show_help = false;
};

struct FileDialogState {
  bool open = false;
  bool saving = false;
  std::string title;
  std::string extension;  // ".ssproj"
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
  int keypad1 = -1, keypad3 = -1, keypad7 = -1;
  int digit1 = -1;  // digits 1..4 are consecutive from here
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
  const std::deque<Message>& messages;
  const KeyBindings& keys;
};

}  // namespace ss
