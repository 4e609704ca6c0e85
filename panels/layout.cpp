#include <algorithm>

#include "panels/panels.hpp"

namespace ss {

StudioLayout compute_layout(ImVec2 display, float menu_height) {
  StudioLayout l;
  l.menu_height = menu_height;
  const float w = std::max(display.x, 320.f), h = std::max(display.y, 240.f);
  const float bar_h = 30.f, status_h = 26.f;
  const float side_w = std::clamp(w * 0.2f, 200.f, 320.f);
  const float top = menu_height + bar_h;
  const float body_h = std::max(h - top - status_h, 50.f);
  l.workspace_bar = {{0, menu_height}, {w, bar_h}};
  l.outliner = {{0, top}, {side_w, body_h * 0.5f}};
  l.workspace_panel = {{0, top + body_h * 0.5f}, {side_w, body_h * 0.5f}};
  l.inspector = {{w - side_w, top}, {side_w, body_h}};
  l.viewport = {{side_w, top}, {std::max(w - 2 * side_w, 50.f), body_h}};
  l.status_bar = {{0, h - status_h}, {w, status_h}};
  return l;
}

bool begin_fixed_window(const char* name, const Rect& rect, ImGuiWindowFlags extra) {
  ImGui::SetNextWindowPos(rect.pos);
  ImGui::SetNextWindowSize(rect.size);
  return ImGui::Begin(name, nullptr, kFixedWindow | extra);
}

void undo_begin_if_activated(StudioContext& ctx, const char* label, const std::string& merge_key) {
  if (ImGui::IsItemActivated()) ctx.undo.begin(label, merge_key);
}

void undo_commit_if_deactivated(StudioContext& ctx) {
  if (ImGui::IsItemDeactivated() && ctx.undo.in_step()) ctx.undo.commit();
}

}  // namespace ss
