// Scan workspace: a time-of-flight capture (one depth camera, a person turning) to one mesh of
// body and hairstyle: the capture, the options, start and cancel with the stage under way, ε per
// refinement iteration, the views in their colours as registered or refined with the hair
// region marked, the figures against the simulator's truth, and the hand-over to Groom.
#include <algorithm>
#include <cstdio>

#include "panels/panels.hpp"
#include "panels/scan_panel.hpp"

namespace ss {

namespace {

void capture_section(ScanPanelContext& ctx) {
  ScanViewState& st = ctx.scan;
  if (ImGui::Button("Open time-of-flight capture..."))
    open_folder_dialog(
        ctx.file_dialog, "Open a time-of-flight capture (capture.json, view folders)",
        [&cmd = ctx.commands](const std::filesystem::path& p) { cmd.open_scan_capture(p); });
  if (st.folder.empty()) {
    ImGui::TextWrapped(
        "A folder of depth and amplitude frames per view (docs/scan-format.md), recorded or made "
        "by `strand-studio tof-sim`.");
    return;
  }
  ImGui::Text("%s: %d views x %d frames%s", st.folder.filename().string().c_str(), st.views,
              st.frames, st.has_truth ? ", with truth" : "");
}

void options_section(ScanPanelContext& ctx) {
  scan::ScanOptions& o = ctx.scan.options;
  ImGui::BeginDisabled(ctx.scan.running);
  ImGui::SetNextItemWidth(-1);
  ImGui::SliderInt("##iterations", &o.max_refine_iterations, 0, 15, "%d refinement iterations");
  ImGui::SetNextItemWidth(-1);
  ImGui::SliderInt("##depth", &o.poisson_depth, 5, 10, "Poisson depth %d");
  float turn = o.turn_step_rad * 57.29578f;
  ImGui::SetNextItemWidth(-1);
  if (ImGui::SliderFloat("##turn", &turn, 10.f, 90.f, "turn %.0f deg between views"))
    o.turn_step_rad = turn / 57.29578f;
  ImGui::Checkbox("Naive baseline", &o.baseline);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("with the simulator's truth: also average + rigid + Poisson, measured");
  ImGui::EndDisabled();
}

void run_section(ScanPanelContext& ctx, const std::vector<double>& eps, const std::string& stage,
                 double fraction) {
  ScanViewState& st = ctx.scan;
  if (st.folder.empty()) return;
  if (!st.running) {
    if (ImGui::Button(st.result ? "Scan again" : "Scan")) ctx.commands.start_scan();
  } else {
    if (ImGui::Button("Cancel")) ctx.commands.cancel_scan();
    ImGui::SameLine();
    char overlay[64];
    std::snprintf(overlay, sizeof overlay, "%s %.0f%%", stage.c_str(), 100 * fraction);
    ImGui::ProgressBar(static_cast<float>(fraction), ImVec2(-1, 0), overlay);
  }
  if (eps.empty()) return;
  std::vector<float> values(eps.begin(), eps.end());
  char overlay[96];
  std::snprintf(overlay, sizeof overlay, "eps %.2f cm -> %.2f cm", eps.front(), eps.back());
  const float top = *std::max_element(values.begin(), values.end());
  ImGui::TextUnformatted("eps (rigid, then per iteration)");
  ImGui::PlotLines("##eps", values.data(), static_cast<int>(values.size()), 0, overlay, 0.f,
                   top * 1.1f, ImVec2(-1, 70));
}

void display_section(ScanPanelContext& ctx) {
  ScanViewState& st = ctx.scan;
  if (!st.result) return;
  ImGui::Separator();
  bool refined = st.show_refined;
  if (ImGui::RadioButton("Registered", !refined)) ctx.commands.show_scan_refined(false);
  ImGui::SameLine();
  if (ImGui::RadioButton("Refined", refined)) ctx.commands.show_scan_refined(true);
  ViewSettings& s = ctx.viewport.settings[static_cast<int>(Workspace::Scan)];
  ImGui::SameLine();
  ImGui::Checkbox("Hair region", &s.mesh_label_colors);
  // The views and the final mesh overlap: one of them is shown.
  int shown = st.show_views ? 0 : 1;
  const bool pick_views = ImGui::RadioButton("Views", &shown, 0);
  ImGui::SameLine();
  const bool pick_mesh = ImGui::RadioButton("Final mesh", &shown, 1);
  if (pick_views || pick_mesh) {
    st.show_views = shown == 0;
    ctx.undo.begin(st.show_views ? "Show scan views" : "Show scan mesh");
    for (NodeId id : st.view_nodes)
      if (id && ctx.scene.contains(id)) ctx.scene.set_visible(id, st.show_views);
    if (ctx.scene.contains(st.mesh_node)) ctx.scene.set_visible(st.mesh_node, !st.show_views);
    ctx.undo.commit();
  }
  const std::size_t n = st.result->views.size();
  for (std::size_t v = 0; v < n; ++v) {
    const auto& m = st.registered_meshes.size() > v ? st.registered_meshes[v] : nullptr;
    const auto c =
        m && m->display_color ? *m->display_color : std::array<float, 3>{0.4f, 0.4f, 0.4f};
    ImGui::ColorButton(("##view" + std::to_string(v)).c_str(), ImVec4(c[0], c[1], c[2], 1.f),
                       ImGuiColorEditFlags_NoTooltip, ImVec2(12, 12));
    ImGui::SameLine();
    if (m)
      ImGui::Text(
          "view %zu: %zu vertices, %zu%% hair", v, st.result->views[v].size(),
          100 * m->count_label(RegionLabel::Hair) / std::max<std::size_t>(1, m->labels.size()));
    else
      ImGui::TextDisabled("view %zu: left out", v);
  }
  if (ImGui::Button("Send hair mesh to Groom")) ctx.commands.send_scan_to_groom();
}

void report_section(const scan::ScanReport& r) {
  ImGui::Separator();
  if (!ImGui::BeginTable("scan-report", 3, ImGuiTableFlags_BordersInnerH)) return;
  ImGui::TableSetupColumn("");
  ImGui::TableSetupColumn("scan");
  ImGui::TableSetupColumn("naive");
  ImGui::TableHeadersRow();
  auto row = [](const char* name, double a, const std::optional<double>& b) {
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(name);
    ImGui::TableNextColumn();
    ImGui::Text("%.2f cm", a);
    ImGui::TableNextColumn();
    if (b)
      ImGui::Text("%.2f cm", *b);
    else
      ImGui::TextDisabled("-");
  };
  row("eps", r.eps_after_cm, r.eps_before_cm);
  if (r.gt_mean_cm) {
    row("to truth, mean", *r.gt_mean_cm, r.naive_gt_mean_cm);
    row("to truth, p95", *r.gt_p95_cm, r.naive_gt_p95_cm);
    row("hair, mean", r.gt_hair_mean_cm.value_or(0), r.naive_gt_hair_mean_cm);
    row("hair, p95", r.gt_hair_p95_cm.value_or(0), r.naive_gt_hair_p95_cm);
  }
  ImGui::EndTable();
  std::string times;
  char part[48];
  for (const auto& [stage, seconds] : r.seconds_per_stage) {
    std::snprintf(part, sizeof part, "%s%s %.1f s", times.empty() ? "" : ", ", stage.c_str(),
                  seconds);
    times += part;
  }
  ImGui::TextWrapped("%.1f s to the mesh (%s)", r.seconds_total, times.c_str());
  ImGui::TextDisabled("naive: average meshes, rigid registration, Poisson");
}

}  // namespace

void draw_scan_view(ScanPanelContext& ctx, const Rect& rect) {
  begin_workspace_panel("Scan", rect);
  ScanViewState& st = ctx.scan;
  std::vector<double> eps;
  std::string stage;
  double fraction = 0;
  if (st.run) {
    std::lock_guard<std::mutex> lock(st.run->mutex);
    eps = st.run->eps_cm;
    stage = st.run->stage;
    fraction = st.run->stage_fraction;
  }
  capture_section(ctx);
  ImGui::Separator();
  options_section(ctx);
  run_section(ctx, eps, stage, fraction);
  display_section(ctx);
  if (st.result) report_section(st.result->report);
  end_workspace_panel();
}

}  // namespace ss
