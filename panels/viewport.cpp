// The 3D viewport: draws the scene through the render engine and turns mouse gestures into camera
// moves (orbit, pan, zoom) and clicks into selection. It re-renders only when the picture would
// change, and draws a subset of strands while the camera moves.
#include <cmath>
#include <cstring>

#include "panels/panels.hpp"
#include "render/picking.hpp"
#include "render/scene_bounds.hpp"

namespace ss {

namespace {

std::uint64_t fnv1a(std::uint64_t h, const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

template <class T>
std::uint64_t mix(std::uint64_t h, const T& value) {
  return fnv1a(h, &value, sizeof(T));
}

std::uint64_t settings_key(std::uint64_t h, const ViewSettings& s) {
  h = mix(h, s.strand_style);
  h = mix(h, s.strand_color);
  h = fnv1a(h, s.uniform_color.data(), sizeof(float) * 3);
  h = mix(h, s.ribbon_width);
  h = mix(h, s.point_size);
  h = mix(h, s.gaussian_radius_m);
  h = mix(h, s.mip_filter_px2);
  for (bool b : {s.mip_filter, s.mesh_wireframe, s.mesh_label_colors, s.show_grid, s.show_axes,
                 s.show_cameras, s.show_guides})
    h = mix(h, b);
  h = mix(h, s.strand_fraction);
  h = mix(h, s.highlight_camera);
  h = mix(h, s.highlight_guide);
  h = mix(h, s.highlight_point);
  return fnv1a(h, s.background.data(), sizeof(float) * 3);
}

}  // namespace

ViewCamera current_view_camera(const Scene& scene, const ViewportState& viewport, int width,
                               int height) {
  if (viewport.rig_camera >= 0)
    if (const Node* rig_node = scene.first_of_kind(NodeKind::CameraRig))
      if (auto rig = rig_node->as<CameraRigData>();
          rig && viewport.rig_camera < static_cast<int>(rig->cameras.size())) {
        const Camera& cam = rig->cameras[static_cast<std::size_t>(viewport.rig_camera)];
        const Bounds b = scene_bounds(scene, true);
        const float d = b.empty() ? 1.f : (b.center() - cam.center().cast<float>()).norm();
        const float r = std::max(b.radius(), 0.1f);
        return view_from_camera(cam, width, height, std::max(1e-3f, d - 2.f * r), d + 4.f * r);
      }
  return viewport.orbit.view(width, height);
}

namespace {

// Orbit, pan and zoom from this frame's mouse input over the canvas.
void move_camera(ViewportState& vp, bool tool_owns_left, bool hovered, int height) {
  ImGuiIO& io = ImGui::GetIO();
  vp.camera_moving = false;
  if (ImGui::IsItemActive()) {
    const ImVec2 d = io.MouseDelta;
    const bool moved = d.x != 0.f || d.y != 0.f;
    const bool pan = ImGui::IsMouseDown(ImGuiMouseButton_Right) ||
                     (ImGui::IsMouseDown(ImGuiMouseButton_Middle) && io.KeyShift);
    const bool orbit =
        !pan && ((!tool_owns_left && ImGui::IsMouseDragging(ImGuiMouseButton_Left, 2.f)) ||
                 ImGui::IsMouseDown(ImGuiMouseButton_Middle));
    if (moved && (pan || orbit)) {
      vp.rig_camera = -1;
      if (pan)
        vp.orbit.pan(d.x, d.y, height);
      else
        vp.orbit.orbit(d.x, d.y);
    }
    vp.camera_moving = pan || orbit;
  }
  if (hovered && io.MouseWheel != 0.f) {
    vp.rig_camera = -1;
    vp.orbit.zoom(io.MouseWheel);
    vp.camera_moving = true;
  }
}

// A click without a drag selects what is under the cursor (nothing: clears the selection).
void click_select(StudioContext& ctx, const ViewCamera& camera, ImVec2 origin) {
  const ImGuiIO& io = ImGui::GetIO();
  if (!ImGui::IsItemDeactivated() || !ImGui::IsMouseReleased(ImGuiMouseButton_Left) ||
      io.MouseDragMaxDistanceSqr[ImGuiMouseButton_Left] >= 4.f)
    return;
  const auto hit = pick(ctx.scene, camera, io.MousePos.x - origin.x, io.MousePos.y - origin.y);
  ctx.undo.begin("Select");
  ctx.scene.select_only(hit ? hit->node : 0);
  ctx.undo.commit();
}

// Renders the picture when anything it depends on changed.
void render_if_changed(StudioContext& ctx, const ViewCamera& camera, int width, int height,
                       const ViewSettings& settings) {
  ViewportState& vp = ctx.viewport;
  std::uint64_t key = 0xcbf29ce484222325ull;
  key = mix(key, ctx.scene.version());
  key = fnv1a(key, camera.view.data(), sizeof(float) * 16);
  key = fnv1a(key, camera.projection.data(), sizeof(float) * 16);
  key = mix(key, width);
  key = mix(key, height);
  key = settings_key(key, settings);
  // A workspace may draw a scene of its own (the Animate workspace's current frame).
  const Scene* shown = ctx.active.display_scene();
  key = mix(key, shown ? ctx.active.display_version() : 0);
  key = mix(key, static_cast<int>(ctx.workspace));
  if (key == vp.rendered_key) return;
  ctx.engine.render(shown ? *shown : ctx.scene, camera, settings);
  vp.rendered_key = key;
  vp.last_render_ms = ctx.engine.stats().cpu_ms;
}

void draw_picture_and_overlays(StudioContext& ctx, const ViewportFrame& frame,
                               const ViewSettings& settings) {
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 o = frame.origin;
  // The engine's target is bottom-up; flip it with the texture coordinates.
  draw->AddImage(reinterpret_cast<ImTextureID>(ctx.engine.color_texture()), o,
                 ImVec2(o.x + frame.width, o.y + frame.height), ImVec2(0, 1), ImVec2(1, 0));
  const FrameStats& stats = ctx.engine.stats();
  char overlay[160];
  std::snprintf(overlay, sizeof(overlay), "%s  |  %.2fM segments%s",
                ctx.viewport.rig_camera >= 0 ? "Camera view" : "Orbit",
                static_cast<double>(stats.segments_drawn) * 1e-6,
                settings.strand_fraction < 1.f ? "  (moving: reduced detail)" : "");
  draw->AddText(ImVec2(o.x + 8, o.y + 6), IM_COL32(230, 230, 230, 200), overlay);
  ctx.active.draw_viewport_overlay(frame);
}

}  // namespace

void draw_viewport(StudioContext& ctx, const Rect& rect) {
  ViewportState& vp = ctx.viewport;
  if (ctx.active.replaces_viewport()) {
    vp.hovered = ImGui::IsMouseHoveringRect(
        rect.pos, ImVec2(rect.pos.x + rect.size.x, rect.pos.y + rect.size.y));
    ctx.active.draw_viewport_replacement(rect);
    draw_help_overlay(ctx, rect);
    return;
  }
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  begin_fixed_window("Viewport", rect,
                     ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar |
                         ImGuiWindowFlags_NoScrollWithMouse);
  ImGui::PopStyleVar();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const int width = std::max(1, static_cast<int>(avail.x));
  const int height = std::max(1, static_cast<int>(avail.y));
  vp.screen_x = origin.x;
  vp.screen_y = origin.y;
  vp.width = width;
  vp.height = height;

  ImGui::InvisibleButton("##canvas", ImVec2(static_cast<float>(width), static_cast<float>(height)),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                             ImGuiButtonFlags_MouseButtonMiddle);
  const bool hovered = ImGui::IsItemHovered();
  vp.hovered = hovered;
  // A workspace tool owns the left button (Alt gives it back to the camera, as in DCC tools).
  const bool tool_owns_left = ctx.active.tool_owns_mouse() && !ImGui::GetIO().KeyAlt;
  const float w = static_cast<float>(width), h = static_cast<float>(height);
  if (tool_owns_left) {
    const ViewCamera before = current_view_camera(ctx.scene, vp, width, height);
    ctx.active.handle_viewport_tool({before, origin, w, h, hovered});
  }
  // The gizmo of the selected node takes the left button over its handles.
  const bool gizmo_owns_left =
      !tool_owns_left &&
      update_transform_gizmo(ctx, current_view_camera(ctx.scene, vp, width, height), origin);
  move_camera(vp, tool_owns_left || gizmo_owns_left, hovered, height);
  const ViewCamera camera = current_view_camera(ctx.scene, vp, width, height);
  if (!tool_owns_left && !gizmo_owns_left) click_select(ctx, camera, origin);

  ViewSettings settings = vp.settings[static_cast<int>(ctx.workspace)];
  ctx.active.adjust_view_settings(settings);
  // Camera moves and continuous edits (a transform drag is an open undo step) draw reduced detail.
  const bool interacting = vp.camera_moving || ctx.undo.in_step();
  settings.strand_fraction = interacting ? vp.moving_strand_fraction : 1.f;
  render_if_changed(ctx, camera, width, height, settings);
  draw_picture_and_overlays(ctx, {camera, origin, w, h, hovered}, settings);
  if (!tool_owns_left) draw_transform_gizmo(ctx, camera, origin);
  ImGui::End();
  draw_help_overlay(ctx, rect);
}

std::vector<HelpRow> help_overlay_rows(const std::vector<Shortcut>& studio,
                                       const std::vector<WorkspaceModule*>& workspaces) {
  // Mouse gestures are not keys: they are listed beside the shortcut tables.
  static constexpr const char* kGestures[][2] = {
      {"Left drag / Middle drag", "Orbit"},
      {"Right drag / Shift+Middle drag", "Pan"},
      {"Wheel", "Zoom"},
      {"Click", "Select (empty space clears)"},
      {"Alt+drag", "Orbit while a workspace tool is active"},
  };
  std::vector<HelpRow> rows;
  for (const auto& g : kGestures) rows.push_back({"Mouse", g[0], g[1]});
  for (const Shortcut& s : studio) rows.push_back({"Studio", chord_label(s), s.action});
  for (const WorkspaceModule* module : workspaces)
    for (const Shortcut& s : module->shortcuts())
      rows.push_back({module->info().name, chord_label(s), s.action});
  return rows;
}

void draw_help_overlay(StudioContext& ctx, const Rect& viewport) {
  if (!ctx.viewport.show_help) return;
  ImGui::SetNextWindowPos(ImVec2(viewport.pos.x + 16, viewport.pos.y + 30));
  ImGui::SetNextWindowBgAlpha(0.85f);
  if (ImGui::Begin("Shortcuts", &ctx.viewport.show_help,
                   ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings |
                       ImGuiWindowFlags_NoMove)) {
    if (ImGui::BeginTable("keys", 2)) {
      std::string section;
      for (const HelpRow& row : help_overlay_rows(ctx.shortcuts, ctx.workspaces)) {
        if (row.section != section) {
          section = row.section;
          ImGui::TableNextRow();
          ImGui::TableNextColumn();
          ImGui::TextDisabled("%s", section.c_str());
        }
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(row.keys.c_str());
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(row.action.c_str());
      }
      ImGui::EndTable();
    }
  }
  ImGui::End();
}

}  // namespace ss
