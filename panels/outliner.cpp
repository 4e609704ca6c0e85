// The scene tree: nodes with their children, visibility toggles and selection.
#include <string>

#include "panels/panels.hpp"

namespace ss {

namespace {

const char* kind_icon(NodeKind kind) {
  switch (kind) {
    case NodeKind::Group:
      return "[G]";
    case NodeKind::Mesh:
      return "[M]";
    case NodeKind::StrandSet:
      return "[S]";
    case NodeKind::GuideSet:
      return "[C]";
    case NodeKind::CameraRig:
      return "[R]";
    case NodeKind::ImageLayer:
      return "[I]";
    case NodeKind::PoseTrack:
      return "[P]";
  }
  return "[?]";
}

void draw_node(StudioContext& ctx, NodeId id) {
  const Node& node = *ctx.scene.find(id);
  ImGui::PushID(static_cast<int>(id));
  bool visible = node.visible;
  ImGui::PushStyleVar(ImGuiStyleVar_FramePadding, ImVec2(1, 1));
  if (ImGui::Checkbox("##visible", &visible)) {
    ctx.undo.begin(visible ? "Show " + node.name : "Hide " + node.name);
    ctx.scene.set_visible(id, visible);
    ctx.undo.commit();
  }
  ImGui::PopStyleVar();
  ImGui::SameLine();
  const auto children = ctx.scene.children(id);
  ImGuiTreeNodeFlags flags = ImGuiTreeNodeFlags_OpenOnArrow | ImGuiTreeNodeFlags_SpanAvailWidth |
                             ImGuiTreeNodeFlags_DefaultOpen;
  if (children.empty()) flags |= ImGuiTreeNodeFlags_Leaf;
  if (node.selected) flags |= ImGuiTreeNodeFlags_Selected;
  const std::string label = std::string(kind_icon(node.kind)) + " " + node.name;
  const bool open = ImGui::TreeNodeEx("##node", flags, "%s", label.c_str());
  if (ImGui::IsItemClicked() && !ImGui::IsItemToggledOpen()) {
    ctx.undo.begin("Select " + node.name);
    if (ImGui::GetIO().KeyCtrl)
      ctx.scene.set_selected(id, !node.selected);
    else
      ctx.scene.select_only(id);
    ctx.undo.commit();
  }
  if (ImGui::BeginPopupContextItem("##context")) {
    if (ImGui::MenuItem("Frame")) {
      ctx.scene.select_only(id);
      ctx.commands.frame_selection();
    }
    if (ImGui::MenuItem("Delete")) {
      ctx.undo.begin("Delete " + node.name);
      ctx.scene.remove(id);
      ctx.undo.commit();
    }
    ImGui::EndPopup();
  }
  if (open) {
    // `node` may be gone after a delete above; children were listed before.
    for (NodeId child : children)
      if (ctx.scene.contains(child)) draw_node(ctx, child);
    ImGui::TreePop();
  }
  ImGui::PopID();
}

}  // namespace

void draw_outliner(StudioContext& ctx, const Rect& rect) {
  begin_fixed_window("Outliner", rect);
  if (ctx.scene.size() == 0) ImGui::TextDisabled("Empty scene. File > Demo scene loads one.");
  for (NodeId id : ctx.scene.children(0))
    if (ctx.scene.contains(id)) draw_node(ctx, id);
  ImGui::End();
}

}  // namespace ss
