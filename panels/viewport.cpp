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

ViewCamera current_view_camera(const StudioContext& ctx, int width, int height) {
  if (ctx.viewport.rig_camera >= 0)
    if (const Node* rig_node = ctx.scene.first_of_kind(NodeKind::CameraRig))
      if (auto rig = rig_node->as<CameraRigData>();
          rig && ctx.viewport.rig_camera < static_cast<int>(rig->cameras.size())) {
        const Camera& cam = rig->cameras[static_cast<std::size_t>(ctx.viewport.rig_camera)];
        const Bounds b = scene_bounds(ctx.scene, true);
        const float d = b.empty() ? 1.f : (b.center() - cam.center().cast<float>()).norm();
        const float r = std::max(b.radius(), 0.1f);
        return view_from_camera(cam, width, height, std::max(1e-3f, d - 2.f * r), d + 4.f * r);
      }
  return ctx.viewport.orbit.view(width, height);
}

void draw_viewport(StudioContext& ctx, const Rect& rect) {
  if (ctx.workspace == Workspace::Capture && ctx.capture.image_view) {
    draw_camera_image(ctx, rect);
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
  ViewportState& vp = ctx.viewport;
  vp.screen_x = origin.x;
  vp.screen_y = origin.y;
  vp.width = width;
  vp.height = height;

  ImGui::InvisibleButton("##canvas", ImVec2(static_cast<float>(width), static_cast<float>(height)),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                             ImGuiButtonFlags_MouseButtonMiddle);
  const bool hovered = ImGui::IsItemHovered();
  const bool active = ImGui::IsItemActive();
  ImGuiIO& io = ImGui::GetIO();
  vp.camera_moving = false;
  // A Groom tool owns the left button (Alt gives it back to the camera, as in DCC tools).
  const bool tool_owns_left =
      ctx.workspace == Workspace::Groom && ctx.groom.tool != GroomTool::Select && !io.KeyAlt;
  if (tool_owns_left)
    handle_groom_tool(ctx, current_view_camera(ctx, width, height), origin, hovered);
  if (active) {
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
  const ViewCamera camera = current_view_camera(ctx, width, height);

  // A click without a drag selects what is under the cursor (nothing: clears the selection).
  if (!tool_owns_left && ImGui::IsItemDeactivated() &&
      ImGui::IsMouseReleased(ImGuiMouseButton_Left) &&
      io.MouseDragMaxDistanceSqr[ImGuiMouseButton_Left] < 4.f) {
    const auto hit = pick(ctx.scene, camera, io.MousePos.x - origin.x, io.MousePos.y - origin.y);
    ctx.undo.begin("Select");
    if (hit)
      ctx.scene.select_only(hit->node);
    else
      ctx.scene.select_only(0);
    ctx.undo.commit();
  }
  if (hovered && !io.WantTextInput) {
    if (key_pressed(ctx.keys.f)) ctx.commands.frame_selection();
    if (key_pressed(ImGui::GetKeyIndex(ImGuiKey_Home))) ctx.commands.frame_all();
    if (key_pressed(ctx.keys.keypad1))
      vp.rig_camera = -1, vp.orbit.azimuth = 0.f, vp.orbit.elevation = 0.f;
    if (key_pressed(ctx.keys.keypad3))
      vp.rig_camera = -1, vp.orbit.azimuth = 1.5707963f, vp.orbit.elevation = 0.f;
    if (key_pressed(ctx.keys.keypad7)) vp.rig_camera = -1, vp.orbit.elevation = 1.55f;
  }

  ViewSettings settings = vp.settings[static_cast<int>(ctx.workspace)];
  if (ctx.workspace == Workspace::Capture) settings.highlight_camera = ctx.capture.camera;
  if (ctx.workspace == Workspace::Groom) {
    settings.highlight_guide = ctx.groom.guide;
    settings.highlight_point = ctx.groom.point;
  }
  // Camera moves and continuous edits (a transform drag is an open undo step) draw reduced detail.
  const bool interacting = vp.camera_moving || ctx.undo.in_step();
  settings.strand_fraction = interacting ? vp.moving_strand_fraction : 1.f;
  std::uint64_t key = 0xcbf29ce484222325ull;
  key = mix(key, ctx.scene.version());
  key = fnv1a(key, camera.view.data(), sizeof(float) * 16);
  key = fnv1a(key, camera.projection.data(), sizeof(float) * 16);
  key = mix(key, width);
  key = mix(key, height);
  key = settings_key(key, settings);
  // The Animate workspace draws the current frame of its bake in place of the rest groom.
  const bool animated = ctx.workspace == Workspace::Animate && ctx.animate.display;
  key = mix(key, animated ? ctx.animate.display_version : 0);
  if (key != vp.rendered_key) {
    ctx.engine.render(animated ? *ctx.animate.display : ctx.scene, camera, settings);
    vp.rendered_key = key;
    vp.last_render_ms = ctx.engine.stats().cpu_ms;
  }
  ImDrawList* draw = ImGui::GetWindowDrawList();
  // The engine's target is bottom-up; flip it with the texture coordinates.
  draw->AddImage(reinterpret_cast<ImTextureID>(ctx.engine.color_texture()), origin,
                 ImVec2(origin.x + width, origin.y + height), ImVec2(0, 1), ImVec2(1, 0));

  const FrameStats& stats = ctx.engine.stats();
  char overlay[160];
  std::snprintf(overlay, sizeof(overlay), "%s  |  %.2fM segments%s",
                vp.rig_camera >= 0 ? "Camera view" : "Orbit",
                static_cast<double>(stats.segments_drawn) * 1e-6,
                settings.strand_fraction < 1.f ? "  (moving: reduced detail)" : "");
  draw->AddText(ImVec2(origin.x + 8, origin.y + 6), IM_COL32(230, 230, 230, 200), overlay);
  if (ctx.workspace == Workspace::Groom) draw_groom_overlay(ctx, camera, origin, hovered);
  if (ctx.workspace == Workspace::Animate) draw_animate_overlay(ctx, camera, origin);
  if (ctx.workspace == Workspace::Fit) draw_fit_overlay(ctx, origin, static_cast<float>(width));
  ImGui::End();
  draw_help_overlay(ctx, rect);
}

void draw_help_overlay(StudioContext& ctx, const Rect& viewport) {
  if (key_pressed(ctx.keys.f1)) ctx.viewport.show_help = !ctx.viewport.show_help;
  if (!ctx.viewport.show_help) return;
  ImGui::SetNextWindowPos(ImVec2(viewport.pos.x + 16, viewport.pos.y + 30));
  ImGui::SetNextWindowBgAlpha(0.85f);
  if (ImGui::Begin("Shortcuts", &ctx.viewport.show_help,
                   ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings |
                       ImGuiWindowFlags_NoMove)) {
    static constexpr const char* kRows[][2] = {
        {"Left drag / Middle drag", "Orbit"},
        {"Right drag / Shift+Middle drag", "Pan"},
        {"Wheel", "Zoom"},
        {"Click", "Select (empty space clears)"},
        {"F / Home", "Frame selection / frame all"},
        {"Numpad 1 / 3 / 7", "Front / right / top view"},
        {"Ctrl+Z / Ctrl+Shift+Z, Ctrl+Y", "Undo / redo"},
        {"Ctrl+N / Ctrl+O / Ctrl+S", "New / open / save"},
        {"Delete", "Delete selected nodes"},
        {"Ctrl+1..5", "Capture / Scan / Groom / Fit / Animate"},
        {"Groom: Q / D / G / B", "Select / draw guide / move point / paint scalp"},
        {"Groom: Alt+drag", "Orbit while a tool is active"},
        {"Groom: X / M / Shift+M", "Delete / mirror guide / mirror all"},
        {"Groom: R / W", "Resample / smooth guide"},
        {"Capture image: wheel / drag / F", "Zoom at cursor / pan / fit"},
        {"F1", "Toggle this help"},
    };
    if (ImGui::BeginTable("keys", 2)) {
      for (const auto& row : kRows) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(row[0]);
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(row[1]);
      }
      ImGui::EndTable();
    }
  }
  ImGui::End();
}

}  // namespace ss
