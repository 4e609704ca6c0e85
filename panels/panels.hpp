#pragma once
// The studio's views. Each draws one fixed window of the layout from the context and issues edits
// through the undo stack or commands through StudioCommands.
#include <imgui.h>

#include "panels/studio_context.hpp"

namespace ss {

struct Rect {
  ImVec2 pos, size;
};

// The fixed, docking-free layout, recomputed from the display size every frame.
struct StudioLayout {
  float menu_height = 0;
  Rect workspace_bar, outliner, workspace_panel, viewport, inspector, status_bar;
};
StudioLayout compute_layout(ImVec2 display, float menu_height);

// Menu bar; returns its height.
float draw_main_menu(StudioContext& ctx);
void draw_workspace_bar(StudioContext& ctx, const Rect& rect);
void draw_outliner(StudioContext& ctx, const Rect& rect);
void draw_inspector(StudioContext& ctx, const Rect& rect);
void draw_viewport(StudioContext& ctx, const Rect& rect);
void draw_status_bar(StudioContext& ctx, const Rect& rect);
void draw_capture_view(StudioContext& ctx, const Rect& rect);
void draw_groom_view(StudioContext& ctx, const Rect& rect);
void draw_fit_view(StudioContext& ctx, const Rect& rect);
void draw_scan_view(StudioContext& ctx, const Rect& rect);
void draw_animate_view(StudioContext& ctx, const Rect& rect);
// The Capture workspace's camera picture, drawn in the viewport's place.
void draw_camera_image(StudioContext& ctx, const Rect& rect);
// Camera `camera` of the scene's first rig (and that rig's id), or nullptr.
const Camera* capture_camera(const Scene& scene, int camera, NodeId* rig_id);
// Identifies everything the camera picture depends on: when it changes, the studio composes
// the picture again. 0 when there is no such camera.
std::uint64_t capture_picture_key(const Scene& scene, const CaptureViewState& state);
// Groom tools in the viewport: returns true when the tool handled the mouse this frame.
bool handle_groom_tool(StudioContext& ctx, const ViewCamera& camera, ImVec2 origin, bool hovered);
void draw_groom_overlay(StudioContext& ctx, const ViewCamera& camera, ImVec2 origin, bool hovered);
// Motion trails of the Animate workspace's trailed guides over the viewport picture.
void draw_animate_overlay(StudioContext& ctx, const ViewCamera& camera, ImVec2 origin);
// The Fit workspace's orientation-error image of one view, inset in the viewport.
void draw_fit_overlay(StudioContext& ctx, ImVec2 origin, float width);
// Brings the Groom tools' surface queries and scalp in step with the scene.
void sync_groom_surfaces(StudioContext& ctx);
// The mesh roots snap to: the guide set's mesh when it has a scalp, else the first with one.
NodeId scalp_mesh_node(const Scene& scene);
void draw_file_dialog(StudioContext& ctx);
void draw_help_overlay(StudioContext& ctx, const Rect& viewport);
// The camera the viewport shows at width x height: the orbit camera or a rig camera.
ViewCamera current_view_camera(const StudioContext& ctx, int width, int height);

// Opens the file dialog for opening or saving a file with the given extension.
void open_file_dialog(FileDialogState& state, std::string title, bool saving, std::string extension,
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

// Undoable inline edits: call the first right after the widget (before applying its value) and
// the second after applying, so a whole drag of the widget becomes one undo step.
void undo_begin_if_activated(StudioContext& ctx, const char* label, const std::string& merge_key);
void undo_commit_if_deactivated(StudioContext& ctx);

}  // namespace ss
