// One line at the bottom: the latest message, running jobs with progress and cancel, scene facts.
#include "panels/panels.hpp"

namespace ss {

void draw_status_bar(StudioContext& ctx, const Rect& rect) {
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8, 4));
  begin_fixed_window("##status", rect, ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar);
  ImGui::PopStyleVar();
  for (const JobInfo& job : ctx.jobs.active()) {
    ImGui::PushID(static_cast<int>(job.id));
    ImGui::TextUnformatted(job.name.c_str());
    ImGui::SameLine();
    ImGui::ProgressBar(static_cast<float>(job.fraction), ImVec2(140, 0),
                       job.status.empty() ? nullptr : job.status.c_str());
    ImGui::SameLine();
    if (ImGui::SmallButton("Cancel")) ctx.jobs.cancel(job.id);
    ImGui::SameLine();
    ImGui::PopID();
  }
  if (!ctx.messages.empty()) {
    const Message& m = ctx.messages.back();
    const ImVec4 color = m.level == Message::Error     ? ImVec4(1.f, 0.45f, 0.4f, 1.f)
                         : m.level == Message::Warning ? ImVec4(1.f, 0.8f, 0.3f, 1.f)
                                                       : ImVec4(0.8f, 0.8f, 0.8f, 1.f);
    ImGui::TextColored(color, "%s", m.text.c_str());
    ImGui::SameLine();
  }
  std::size_t strands = 0;
  for (NodeId id : ctx.scene.nodes_of_kind(NodeKind::StrandSet))
    if (auto s = ctx.scene.find(id)->as<StrandSetData>()) strands += s->strand_count();
  char right[160];
  const std::string project = ctx.commands.project_path().empty()
                                  ? std::string("untitled")
                                  : ctx.commands.project_path().filename().string();
  std::snprintf(right, sizeof(right), "%zu nodes  %zu strands  %s%s", ctx.scene.size(), strands,
                project.c_str(), ctx.undo.dirty() ? " (unsaved changes)" : "");
  const float w = ImGui::CalcTextSize(right).x;
  ImGui::SetCursorPosX(std::max(ImGui::GetCursorPosX(), rect.size.x - w - 12));
  ImGui::TextUnformatted(right);
  ImGui::End();
}

}  // namespace ss
