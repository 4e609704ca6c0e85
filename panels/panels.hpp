#pragma once
// The studio's shell views. Each draws one window of the layout from the shell context and
// issues edits through the undo stack or commands through StudioCommands; the workspaces' own
// panels are declared in panels/*_panel.hpp.
#include <imgui.h>

#include "panels/studio_context.hpp"
#include "panels/workspace_module.hpp"

namespace ss {

// Widths of the side columns, in pixels at UI scale 1; the user drags the borders to change them.
struct PanelWidths {
  float left = 0;               // 0: a fifth of the window, within [220, 340]
  float right = 0;              // 0: the same as the left
  float outliner_share = 0.4f;  // of the left column's height, above the workspace panel
};

// The docking-free layout, recomputed from the display size every frame.
struct StudioLayout {
  float menu_height = 0;
  Rect workspace_bar, outliner, workspace_panel, viewport, inspector, status_bar;
};
StudioLayout compute_layout(ImVec2 display, float menu_height, const PanelWidths& widths = {},
                            float ui_scale = 1.f);
// The draggable borders between the side columns and the viewport (and between the outliner and
// the workspace panel); updates `widths` while one is dragged. Returns true while dragging.
bool drag_panel_borders(const StudioLayout& layout, PanelWidths& widths, float ui_scale);

// Menu bar; returns its height.
float draw_main_menu(StudioContext& ctx);
void draw_workspace_bar(StudioContext& ctx, const Rect& rect);
void draw_outliner(StudioContext& ctx, const Rect& rect);
void draw_inspector(StudioContext& ctx, const Rect& rect);
void draw_viewport(StudioContext& ctx, const Rect& rect);
void draw_status_bar(StudioContext& ctx, const Rect& rect);
void draw_file_dialog(FileDialogState& state);
// The import dialog (a modal): what the file holds, units, up axis and kind; Import issues
// commands.import_file.
void draw_import_dialog(StudioContext& ctx);
void draw_help_overlay(StudioContext& ctx, const Rect& viewport);
// What the help overlay (F1) lists: mouse gestures, then the studio's shortcut table, then each
// workspace's, in the registry's order.
struct HelpRow {
  std::string section, keys, action;
};
std::vector<HelpRow> help_overlay_rows(const std::vector<Shortcut>& studio,
                                       const std::vector<WorkspaceModule*>& workspaces);
// The camera the viewport shows at width x height: the orbit camera or a rig camera.
// The transform gizmo of the single selected node (not a camera rig): updates the handle under
// the mouse and, while the left button drags one, the node's transform, one undo step per drag.
// True while it owns the left button (a handle is hovered or dragged). `origin` is the
// picture's top-left corner on screen.
bool update_transform_gizmo(StudioContext& ctx, const ViewCamera& camera, ImVec2 origin);
// Draws the gizmo over the picture.
void draw_transform_gizmo(StudioContext& ctx, const ViewCamera& camera, ImVec2 origin);
// Its mode (move, rotate, scale) and snapping, for the inspector.
void draw_gizmo_options(GizmoState& gizmo);

ViewCamera current_view_camera(const Scene& scene, const ViewportState& viewport, int width,
                               int height);

// Opens the file dialog for opening or saving a file with the given extension.
void open_file_dialog(FileDialogState& state, std::string title, bool saving, std::string extension,
                      std::function<void(const std::filesystem::path&)> on_accept);

// Opens the file dialog for opening a file of any importable format (file_formats()).
void open_import_file_dialog(FileDialogState& state,
                             std::function<void(const std::filesystem::path&)> on_accept);

// Opens the file dialog for saving a whole scene (.glb by default, or any format export_scene
// writes: file_formats() rows with writes_scene).
void open_export_file_dialog(FileDialogState& state, std::string title,
                             std::function<void(const std::filesystem::path&)> on_accept);

// Opens the file dialog for choosing a folder: it accepts the folder it shows.
void open_folder_dialog(FileDialogState& state, std::string title,
                        std::function<void(const std::filesystem::path&)> on_accept);

// Flags shared by the fixed windows of the layout.
constexpr ImGuiWindowFlags kFixedWindow =
    ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
    ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBringToFrontOnFocus;
// Begins a fixed window at `rect`; always pair with ImGui::End().
bool begin_fixed_window(const char* name, const Rect& rect, ImGuiWindowFlags extra = 0);

// A workspace's panel window: labels get half of its width (the widgets the other half), so they
// are not cut at 1280 x 720. Always pair with end_workspace_panel().
void begin_workspace_panel(const char* name, const Rect& rect);
void end_workspace_panel();
// SameLine() when a button labelled `next_label` still fits on this line; otherwise the next
// item starts a new line (panels narrower than their rows of buttons).
void same_line_if_room(const char* next_label, float extra_width = 0.f);

// Undoable inline edits: call the first right after the widget (before applying its value) and
// the second after applying, so a whole drag of the widget becomes one undo step.
void undo_begin_if_activated(UndoStack& undo, const char* label, const std::string& merge_key);
void undo_commit_if_deactivated(UndoStack& undo);

}  // namespace ss
