#include <algorithm>

#include "panels/panels.hpp"

namespace ss {

namespace {

constexpr float kMinSide = 160.f, kMinViewport = 200.f;

// The side columns' widths for a window `w` pixels wide, each kept within what leaves the
// viewport at least kMinViewport (scaled) pixels.
void side_widths(float w, const PanelWidths& widths, float scale, float* left, float* right) {
  const float fallback = std::clamp(w * 0.235f, 240.f * scale, 360.f * scale);
  *left = widths.left > 0 ? widths.left * scale : fallback;
  *right = widths.right > 0 ? widths.right * scale : *left;
  const float room = std::max(w - kMinViewport * scale, 2 * kMinSide * scale);
  *left = std::clamp(*left, kMinSide * scale, room - kMinSide * scale);
  *right = std::clamp(*right, kMinSide * scale, std::max(room - *left, kMinSide * scale));
}

}  // namespace

StudioLayout compute_layout(ImVec2 display, float menu_height, const PanelWidths& widths,
                            float ui_scale) {
  StudioLayout l;
  l.menu_height = menu_height;
  const float s = std::max(ui_scale, 0.5f);
  const float w = std::max(display.x, 320.f), h = std::max(display.y, 240.f);
  const float bar_h = 30.f * s, status_h = 26.f * s;
  float left = 0, right = 0;
  side_widths(w, widths, s, &left, &right);
  const float top = menu_height + bar_h;
  const float body_h = std::max(h - top - status_h, 50.f);
  const float share = std::clamp(widths.outliner_share, 0.15f, 0.85f);
  l.workspace_bar = {{0, menu_height}, {w, bar_h}};
  l.outliner = {{0, top}, {left, body_h * share}};
  l.workspace_panel = {{0, top + body_h * share}, {left, body_h * (1 - share)}};
  l.inspector = {{w - right, top}, {right, body_h}};
  l.viewport = {{left, top}, {std::max(w - left - right, 50.f), body_h}};
  l.status_bar = {{0, h - status_h}, {w, status_h}};
  return l;
}

namespace {

// One invisible splitter button over a border; returns the mouse drag while it is held.
bool splitter(const char* id, ImVec2 pos, ImVec2 size, ImGuiMouseCursor cursor, ImVec2* delta) {
  ImGui::SetNextWindowPos(pos);
  ImGui::SetNextWindowSize(size);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowMinSize, ImVec2(1, 1));
  ImGui::Begin(id, nullptr,
               kFixedWindow | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar |
                   ImGuiWindowFlags_NoBackground);
  ImGui::PopStyleVar(2);
  ImGui::InvisibleButton("##split", size);
  const bool active = ImGui::IsItemActive();
  if (ImGui::IsItemHovered() || active) ImGui::SetMouseCursor(cursor);
  *delta = active ? ImGui::GetIO().MouseDelta : ImVec2(0, 0);
  ImGui::End();
  return active;
}

}  // namespace

bool drag_panel_borders(const StudioLayout& l, PanelWidths& widths, float ui_scale) {
  const float s = std::max(ui_scale, 0.5f), grip = 6.f;
  const float top = l.viewport.pos.y, body_h = l.viewport.size.y;
  ImVec2 d;
  bool dragging = false;
  if (splitter("##split-left", ImVec2(l.viewport.pos.x - grip * 0.5f, top), ImVec2(grip, body_h),
               ImGuiMouseCursor_ResizeEW, &d)) {
    widths.left = (l.outliner.size.x + d.x) / s;
    dragging = true;
  }
  const float right_x = l.inspector.pos.x;
  if (splitter("##split-right", ImVec2(right_x - grip * 0.5f, top), ImVec2(grip, body_h),
               ImGuiMouseCursor_ResizeEW, &d)) {
    widths.right = (l.inspector.size.x - d.x) / s;
    dragging = true;
  }
  if (splitter("##split-outliner", ImVec2(0, l.workspace_panel.pos.y - grip * 0.5f),
               ImVec2(l.outliner.size.x, grip), ImGuiMouseCursor_ResizeNS, &d)) {
    widths.outliner_share = std::clamp((l.outliner.size.y + d.y) / body_h, 0.15f, 0.85f);
    dragging = true;
  }
  return dragging;
}

bool begin_fixed_window(const char* name, const Rect& rect, ImGuiWindowFlags extra) {
  ImGui::SetNextWindowPos(rect.pos);
  ImGui::SetNextWindowSize(rect.size);
  return ImGui::Begin(name, nullptr, kFixedWindow | extra);
}

void begin_workspace_panel(const char* name, const Rect& rect) {
  begin_fixed_window(name, rect);
  ImGui::PushItemWidth(ImGui::GetContentRegionAvail().x * 0.5f);
}

void end_workspace_panel() {
  ImGui::PopItemWidth();
  ImGui::End();
}

void same_line_if_room(const char* next_label, float extra_width) {
  const ImGuiStyle& style = ImGui::GetStyle();
  const float width =
      ImGui::CalcTextSize(next_label, nullptr, true).x + 2 * style.FramePadding.x + extra_width;
  const float right = ImGui::GetItemRectMax().x + style.ItemSpacing.x + width;
  if (right <= ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x) ImGui::SameLine();
}

void undo_begin_if_activated(UndoStack& undo, const char* label, const std::string& merge_key) {
  if (ImGui::IsItemActivated()) undo.begin(label, merge_key);
}

void undo_commit_if_deactivated(UndoStack& undo) {
  if (ImGui::IsItemDeactivated() && undo.in_step()) undo.commit();
}

}  // namespace ss
