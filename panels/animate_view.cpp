// Animate workspace: head-pose tracks and playback.
#include "panels/panels.hpp"

namespace ss {

void draw_animate_view(StudioContext& ctx, const Rect& rect) {
  begin_fixed_window("Animate", rect);
  const auto tracks = ctx.scene.nodes_of_kind(NodeKind::PoseTrack);
  if (tracks.empty()) ImGui::TextDisabled("No pose track in the scene.");
  for (NodeId id : tracks) {
    const Node& node = *ctx.scene.find(id);
    if (auto t = node.as<PoseTrackData>())
      ImGui::Text("%s: %zu frames at %.1f fps", node.name.c_str(), t->frame_count(),
                  t->frames_per_second);
  }
  ImGui::Separator();
  ImGui::TextWrapped(
      "Coming to this workspace: head-motion tracks, inertia-aware guide dynamics driving every "
      "strand, strands rendered as Gaussians, and a playback timeline.");
  ImGui::End();
}

}  // namespace ss
