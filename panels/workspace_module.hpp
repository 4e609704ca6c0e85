#pragma once
// A workspace of the studio as one module: it owns its state and job handles, draws its panel
// and its viewport tools and overlays, lists its shortcuts, saves and loads its part of a
// project's studio section, and forgets everything of a scene that was replaced. The studio holds
// the modules the registry makes (app/workspace_registry.hpp) and calls them; nothing else knows
// what a workspace contains.
#include <imgui.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <vector>

#include "core/jobs/job_runner.hpp"
#include "panels/shortcuts.hpp"
#include "panels/studio_context.hpp"

namespace ss {

struct Rect {
  ImVec2 pos, size;
};

// What the registry says of a workspace.
struct WorkspaceInfo {
  Workspace id;
  const char* name;     // "Capture": the workspace bar, the help
  const char* key;      // "capture": --workspace, settings and project files
  const char* summary;  // one line for --help
};

// The viewport's picture in a workspace: where it is on screen and how it is seen.
struct ViewportFrame {
  const ViewCamera& camera;
  ImVec2 origin;  // top-left corner, screen pixels
  float width, height;
  bool hovered;
};

class WorkspaceModule {
 public:
  virtual ~WorkspaceModule() = default;
  virtual const WorkspaceInfo& info() const = 0;

  // The scene was replaced (New, Open, a demo, a capture): drop every node id, payload and job
  // result of the old one. The new scene is in place when this is called.
  virtual void on_scene_replaced() = 0;
  // Runs each frame before the UI is drawn: job results, regrowing, playback. `now` in seconds;
  // `active` when this is the workspace shown.
  virtual void tick(double /*now*/, bool /*active*/) {}
  // A job finished (any job: modules look for theirs), before its completion ran or after it
  // failed or was cancelled.
  virtual void on_job_finished(const JobOutcome& /*outcome*/) {}
  // The scene nodes the workspace's state names (0 entries left out): after on_scene_replaced
  // none of the old scene's may remain, since a new scene numbers its nodes from 1 again.
  virtual std::vector<NodeId> referenced_nodes() const { return {}; }
  // A job of this workspace is running: the studio keeps drawing frames.
  virtual bool busy() const { return false; }

  virtual void draw_panel(const Rect& rect) = 0;
  // Entries this workspace adds to the File menu (inside the open menu).
  virtual void draw_file_menu() {}
  // The workspace draws the viewport's area itself (the Capture workspace's camera picture).
  virtual bool replaces_viewport() const { return false; }
  virtual void draw_viewport_replacement(const Rect& /*rect*/) {}
  // The workspace's tool owns the left mouse button in the viewport (orbit needs Alt then).
  virtual bool tool_owns_mouse() const { return false; }
  // Runs the tool on this frame's mouse input (called only when tool_owns_mouse()).
  virtual void handle_viewport_tool(const ViewportFrame& /*frame*/) {}
  virtual void draw_viewport_overlay(const ViewportFrame& /*frame*/) {}
  // What the viewport draws instead of the scene (the Animate workspace's current frame), with a
  // version that changes whenever it does; nullptr: the scene.
  virtual const Scene* display_scene() const { return nullptr; }
  virtual std::uint64_t display_version() const { return 0; }
  // Highlights of the workspace's selection in the viewport.
  virtual void adjust_view_settings(ViewSettings& /*settings*/) const {}

  // The workspace's shortcuts: the key handling and the F1 overlay both read this table.
  virtual const std::vector<Shortcut>& shortcuts() const = 0;

  // This workspace's part of a project's studio section, with a "version". load_state throws
  // std::exception for a malformed state; the studio then restores the defaults (reset_state)
  // and says so, and the rest of the project opens.
  virtual nlohmann::json save_state() const { return nlohmann::json::object(); }
  virtual void load_state(const nlohmann::json& /*state*/) {}
  virtual void reset_state() {}
};

}  // namespace ss
