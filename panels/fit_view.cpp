// Fit workspace: strand optimisation against orientation maps and masks.
#include "panels/panels.hpp"

namespace ss {

void draw_fit_view(StudioContext& ctx, const Rect& rect) {
  begin_fixed_window("Fit", rect);
  ViewSettings& s = ctx.viewport.settings[static_cast<int>(Workspace::Fit)];
  const char* modes[] = {"uniform", "root-to-tip", "direction", "stored"};
  int mode = static_cast<int>(s.strand_color);
  if (ImGui::Combo("Strand colour", &mode, modes, 4))
    s.strand_color = static_cast<StrandColorMode>(mode);
  ImGui::TextWrapped(
      "Direction colour shows each strand's projected angle as hue, in the orientation-map "
      "convention (0 = vertical).");
  ImGui::Separator();
  ImGui::TextWrapped(
      "Coming to this workspace: fitting strands to orientation maps, masks and surfaces with live "
      "loss plots, and precision / recall / F-score against a ground truth.");
  ImGui::End();
}

}  // namespace ss
