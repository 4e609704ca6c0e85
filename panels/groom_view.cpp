// Groom workspace: guide curves and the fibres they drive.
#include "panels/panels.hpp"

namespace ss {

void draw_groom_view(StudioContext& ctx, const Rect& rect) {
  begin_fixed_window("Groom", rect);
  ViewSettings& s = ctx.viewport.settings[static_cast<int>(Workspace::Groom)];
  for (NodeId id : ctx.scene.nodes_of_kind(NodeKind::GuideSet)) {
    const Node& node = *ctx.scene.find(id);
    const auto guides = node.as<GuideSetData>();
    if (!guides) continue;
    const Node* mesh = ctx.scene.find(guides->mesh);
    ImGui::Text("%s: %zu guides on %s", node.name.c_str(), guides->curves.strand_count(),
                mesh ? mesh->name.c_str() : "no mesh");
    bool visible = node.visible;
    ImGui::PushID(static_cast<int>(id));
    if (ImGui::Checkbox("Show guides", &visible)) {
      ctx.undo.begin(visible ? "Show guides" : "Hide guides");
      ctx.scene.set_visible(id, visible);
      ctx.undo.commit();
    }
    ImGui::PopID();
  }
  float width_mm = s.ribbon_width * 1e3f;
  if (ImGui::SliderFloat("Ribbon (mm)", &width_mm, 0.1f, 3.f, "%.2f"))
    s.ribbon_width = width_mm * 1e-3f;
  ImGui::Checkbox("Scalp and region colours", &s.mesh_label_colors);
  ImGui::Separator();
  ImGui::TextWrapped(
      "Coming to this workspace: drawing guides on the hair mesh with surface-following strokes, "
      "control-point editing, mirroring, scalp painting, and fibres interpolated live from the "
      "k = 4 nearest guides.");
  ImGui::End();
}

}  // namespace ss
