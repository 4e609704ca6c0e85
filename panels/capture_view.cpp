// Capture workspace: the camera rigs of the scene, looking through a camera, image layers.
#include "panels/panels.hpp"

namespace ss {

void draw_capture_view(StudioContext& ctx, const Rect& rect) {
  begin_fixed_window("Capture", rect);
  const auto rigs = ctx.scene.nodes_of_kind(NodeKind::CameraRig);
  if (rigs.empty()) ImGui::TextDisabled("No camera rig in the scene.");
  for (NodeId id : rigs) {
    const Node& node = *ctx.scene.find(id);
    const auto rig = node.as<CameraRigData>();
    if (!rig) continue;
    ImGui::Text("%s: %zu cameras", node.name.c_str(), rig->cameras.size());
    if (ImGui::BeginListBox("##cams", ImVec2(-1, std::min(160.f, rect.size.y * 0.45f)))) {
      if (ImGui::Selectable("Free orbit", ctx.viewport.rig_camera < 0))
        ctx.viewport.rig_camera = -1;
      for (int i = 0; i < static_cast<int>(rig->cameras.size()); ++i) {
        const Camera& c = rig->cameras[static_cast<std::size_t>(i)];
        char label[96];
        std::snprintf(label, sizeof(label), "%s  %dx%d  %s", c.name.c_str(), c.width, c.height,
                      c.image_path.empty() ? "(no image)" : "");
        if (ImGui::Selectable(label, ctx.viewport.rig_camera == i)) ctx.viewport.rig_camera = i;
      }
      ImGui::EndListBox();
    }
  }
  const auto layers = ctx.scene.nodes_of_kind(NodeKind::ImageLayer);
  ImGui::Text("Image layers: %zu", layers.size());
  ImGui::Separator();
  ImGui::TextWrapped(
      "Coming to this workspace: COLMAP and NeuS camera import, images with hair and body masks, "
      "and 2D orientation maps from 180 Gabor filters with per-pixel variance, inspectable per "
      "pixel.");
  ImGui::End();
}

}  // namespace ss
