// Fit workspace: the strand fit of the open capture folder with its options, start / pause /
// resume / cancel, live plots of every loss term (log scale) and of iterations per second, the
// before/after toggle, one view's orientation-error image and the P/R/F table over iterations.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "panels/fit_panel.hpp"
#include "panels/panels.hpp"

namespace ss {

namespace {

struct TermColumn {
  const char* name;
  double fit::FitTerms::*value;
};
constexpr TermColumn kTerms[] = {
    {"total", &fit::FitTerms::total},         {"orientation", &fit::FitTerms::orientation},
    {"mask", &fit::FitTerms::mask},           {"chamfer", &fit::FitTerms::chamfer},
    {"volume", &fit::FitTerms::volume},       {"length", &fit::FitTerms::length},
    {"curvature", &fit::FitTerms::curvature},
};

// The scene's meshes as hair surfaces the fit can use instead of the visual hull.
void surface_combo(FitPanelContext& ctx) {
  FitViewState& st = ctx.fit;
  const Node* chosen = st.hair_mesh_node ? ctx.scene.find(st.hair_mesh_node) : nullptr;
  if (!chosen || chosen->kind != NodeKind::Mesh) st.hair_mesh_node = 0, chosen = nullptr;
  if (!ImGui::BeginCombo("Hair surface", chosen ? chosen->name.c_str() : "visual hull")) return;
  if (ImGui::Selectable("visual hull", !chosen)) st.hair_mesh_node = 0;
  for (NodeId id : ctx.scene.nodes_of_kind(NodeKind::Mesh))
    if (ImGui::Selectable(ctx.scene.find(id)->name.c_str(), id == st.hair_mesh_node))
      st.hair_mesh_node = id;
  ImGui::EndCombo();
}

// The head the fit roots strands on: the capture's own, or a scene mesh; and the button that
// aligns that mesh to the capture (or finds the capture's head) with its scalp from the masks.
void head_row(FitPanelContext& ctx) {
  FitViewState& st = ctx.fit;
  const Node* chosen = st.head_node ? ctx.scene.find(st.head_node) : nullptr;
  if (!chosen || chosen->kind != NodeKind::Mesh) st.head_node = 0, chosen = nullptr;
  if (ImGui::BeginCombo("Head", chosen ? chosen->name.c_str() : "from the capture")) {
    if (ImGui::Selectable("from the capture", !chosen)) st.head_node = 0;
    for (NodeId id : ctx.scene.nodes_of_kind(NodeKind::Mesh))
      if (ImGui::Selectable(ctx.scene.find(id)->name.c_str(), id == st.head_node))
        st.head_node = id;
    ImGui::EndCombo();
  }
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "from the capture: its head.obj aligned to the masks, else the template bust fitted to "
        "them; a mesh with scalp labels is used as it is");
  const bool busy = st.finding_head || ctx.capture_folder.empty();
  if (busy) ImGui::BeginDisabled();
  if (ImGui::Button(chosen ? "Align to capture" : "Find head")) ctx.commands.find_head();
  if (busy) ImGui::EndDisabled();
  if (st.finding_head) {
    ImGui::SameLine();
    ImGui::TextDisabled("working...");
  }
}

void options_section(FitPanelContext& ctx) {
  FitViewState& st = ctx.fit;
  fit::FitOptions& o = st.job.solver;
  fit::InitOptions& init = st.job.init_options;
  ImGui::InputInt("Iterations", &o.iterations, 50, 500);
  o.iterations = std::clamp(o.iterations, 1, 1000000);
  int strands = static_cast<int>(init.strands);
  if (ImGui::InputInt("Strands", &strands, 500, 5000))
    init.strands = static_cast<std::size_t>(std::clamp(strands, 1, 1000000));
  int method = st.job.init == fit::InitMethod::Grow ? 1 : 0;
  ImGui::RadioButton("Generic groom", &method, 0);
  same_line_if_room("Grow along maps", ImGui::GetFrameHeight());
  ImGui::RadioButton("Grow along maps", &method, 1);
  st.job.init = method == 1 ? fit::InitMethod::Grow : fit::InitMethod::Groom;
  float length_cm = init.length * 100.f;
  if (ImGui::SliderFloat("Length (cm)", &length_cm, 1.f, 80.f, "%.0f"))
    init.length = length_cm / 100.f;
  surface_combo(ctx);
  head_row(ctx);
  float lr = static_cast<float>(o.learning_rate);
  if (ImGui::SliderFloat("Learning rate", &lr, 1e-4f, 0.2f, "%.4f", ImGuiSliderFlags_Logarithmic))
    o.learning_rate = lr;
  ImGui::SliderInt("Views / iteration", &o.views_per_iteration, 0, 64,
                   o.views_per_iteration ? "%d" : "all");
  if (ImGui::TreeNode("Weights")) {
    auto weight = [](const char* label, double* w) {
      float v = static_cast<float>(*w);
      if (ImGui::SliderFloat(label, &v, 0.f, 10.f, "%.4f", ImGuiSliderFlags_Logarithmic)) *w = v;
    };
    weight("orientation", &o.w_orientation);
    weight("mask", &o.w_mask);
    weight("chamfer", &o.w_chamfer);
    weight("volume", &o.w_volume);
    weight("length", &o.w_length);
    weight("curvature", &o.w_curvature);
    ImGui::TreePop();
  }
}

void controls_section(FitPanelContext& ctx) {
  FitViewState& st = ctx.fit;
  const bool no_capture = ctx.capture_folder.empty();
  if (no_capture) {
    ImGui::TextWrapped("Open a capture folder (File > Open capture...) to fit strands to it.");
    return;
  }
  if (!st.running) {
    if (ImGui::Button(st.run ? "Restart" : "Start")) ctx.commands.start_fit();
  } else {
    const bool paused = st.run && st.run->paused.load();
    if (ImGui::Button(paused ? "Resume" : "Pause")) ctx.commands.set_fit_paused(!paused);
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) ctx.commands.cancel_fit();
  }
  if (st.run) {
    ImGui::SameLine();
    ImGui::Checkbox("Before", &st.show_before);
  }
}

void plots_section(FitPanelContext& ctx, const FitRun& run) {
  std::lock_guard<std::mutex> lock(run.mutex);
  const std::size_t n = run.history.size();
  ImGui::Text("%s: iteration %zu / %d", run.status.c_str(), n, run.iterations);
  if (n == 0) return;
  std::vector<float> values(n);
  const float width = ImGui::GetContentRegionAvail().x;
  for (const TermColumn& term : kTerms) {
    float lo = INFINITY, hi = -INFINITY;
    for (std::size_t i = 0; i < n; ++i) {
      const double v = run.history[i].*term.value;
      values[i] = static_cast<float>(std::log10(std::max(v, 1e-12)));
      lo = std::min(lo, values[i]);
      hi = std::max(hi, values[i]);
    }
    char overlay[64];
    std::snprintf(overlay, sizeof(overlay), "%s %.3g", term.name, run.history.back().*term.value);
    ImGui::PlotLines("##term", values.data(), static_cast<int>(n), 0, overlay, lo - 0.05f,
                     hi + 0.05f, ImVec2(width, 22));
  }
  // Iterations per second over a moving window of 10.
  std::vector<float> rate(n);
  for (std::size_t i = 0; i < n; ++i) {
    double sum = 0;
    const std::size_t from = i >= 9 ? i - 9 : 0;
    for (std::size_t k = from; k <= i; ++k) sum += run.seconds[k];
    rate[i] = sum > 0 ? static_cast<float>(static_cast<double>(i - from + 1) / sum) : 0.f;
  }
  char overlay[64];
  std::snprintf(overlay, sizeof(overlay), "%.1f iterations/s", rate.back());
  ImGui::PlotLines("##rate", rate.data(), static_cast<int>(n), 0, overlay, 0.f, FLT_MAX,
                   ImVec2(width, 22));
  (void)ctx;
}

void error_section(FitPanelContext& ctx, FitRun& run) {
  FitViewState& st = ctx.fit;
  const Node* rig_node = ctx.scene.first_of_kind(NodeKind::CameraRig);
  const auto rig = rig_node ? rig_node->as<CameraRigData>() : nullptr;
  const int views = rig ? static_cast<int>(rig->cameras.size()) : 0;
  if (views > 0 && ImGui::SliderInt("Error view", &st.error_view, 0, views - 1))
    run.error_view_request = st.error_view;
  ImGui::Checkbox("Show error image", &st.show_error_image);
}

void metrics_section(const FitRun& run) {
  std::lock_guard<std::mutex> lock(run.mutex);
  if (run.prf.empty()) {
    ImGui::TextDisabled("No ground truth in the capture (strands.hair).");
    return;
  }
  if (ImGui::BeginTable("prf", 4,
                        ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY,
                        ImVec2(0, ImGui::GetTextLineHeightWithSpacing() * 5))) {
    ImGui::TableSetupScrollFreeze(0, 1);
    for (const char* h : {"iteration", "F 2/20", "F 3/30", "F 4/40"}) ImGui::TableSetupColumn(h);
    ImGui::TableHeadersRow();
    // Newest first.
    for (auto it = run.prf.rbegin(); it != run.prf.rend(); ++it) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::Text("%d", it->first);
      for (const PrfScore& s : it->second) {
        ImGui::TableNextColumn();
        ImGui::Text("%.1f", 100 * s.f);
        if (ImGui::IsItemHovered())
          ImGui::SetTooltip("precision %.1f %%, recall %.1f %%", 100 * s.precision, 100 * s.recall);
      }
    }
    ImGui::EndTable();
  }
}

// Strand sets of the scene to score against the capture, their scores side by side.
void compare_section(FitPanelContext& ctx) {
  FitViewState& st = ctx.fit;
  std::erase_if(st.compared, [&](NodeId id) { return !ctx.scene.contains(id); });
  for (NodeId id : ctx.scene.nodes_of_kind(NodeKind::StrandSet)) {
    const auto at = std::find(st.compared.begin(), st.compared.end(), id);
    bool on = at != st.compared.end();
    if (ImGui::Checkbox(ctx.scene.find(id)->name.c_str(), &on)) {
      if (on)
        st.compared.push_back(id);
      else
        st.compared.erase(at);
    }
  }
  const bool idle = !st.scoring && !st.compared.empty() && !ctx.capture_folder.empty();
  if (!idle) ImGui::BeginDisabled();
  if (ImGui::Button("Score sets")) ctx.commands.score_sets();
  if (!idle) ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::Checkbox("Colour by set", &st.color_by_set);
  if (st.scores.empty() || !ImGui::BeginTable("sets", 5, ImGuiTableFlags_Borders)) return;
  for (const char* h : {"set", "F 2/20", "F 3/30", "F 4/40", "error"}) ImGui::TableSetupColumn(h);
  ImGui::TableHeadersRow();
  for (std::size_t i = 0; i < st.scores.size(); ++i) {
    const FitSetScore& s = st.scores[i];
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    const Eigen::Vector3f c = compared_set_color(i);
    ImGui::TextColored(ImVec4(c.x(), c.y(), c.z(), 1), "%s", s.name.c_str());
    for (std::size_t t = 0; t < 3; ++t) {
      ImGui::TableNextColumn();
      if (t < s.score.prf.size())
        ImGui::Text("%.1f", 100 * s.score.prf[t].f);
      else
        ImGui::TextDisabled("-");
    }
    ImGui::TableNextColumn();
    ImGui::Text("%.1f deg", s.score.mean_error_degrees);
  }
  ImGui::EndTable();
}

}  // namespace

Eigen::Vector3f compared_set_color(std::size_t index) {
  static const Eigen::Vector3f kColors[] = {
      {0.95f, 0.55f, 0.15f}, {0.2f, 0.65f, 0.95f}, {0.45f, 0.85f, 0.3f},
      {0.9f, 0.3f, 0.6f},    {0.95f, 0.85f, 0.2f}, {0.6f, 0.45f, 0.95f},
  };
  return kColors[index % std::size(kColors)];
}

void draw_fit_view(FitPanelContext& ctx, const Rect& rect) {
  begin_workspace_panel("Fit", rect);
  controls_section(ctx);
  const bool options_first = !ctx.fit.run && ctx.fit.compared.empty();
  if (ImGui::CollapsingHeader("Options", options_first ? ImGuiTreeNodeFlags_DefaultOpen : 0)) {
    if (ctx.fit.running) ImGui::BeginDisabled();
    options_section(ctx);
    if (ctx.fit.running) ImGui::EndDisabled();
  }
  if (const auto run = ctx.fit.run) {
    if (ImGui::CollapsingHeader("Precision / recall / F-score", ImGuiTreeNodeFlags_DefaultOpen))
      metrics_section(*run);
    if (ImGui::CollapsingHeader("Loss (log scale)", ImGuiTreeNodeFlags_DefaultOpen))
      plots_section(ctx, *run);
    if (ImGui::CollapsingHeader("Orientation error", ImGuiTreeNodeFlags_DefaultOpen))
      error_section(ctx, *run);
  }
  if (ImGui::CollapsingHeader("Compare strand sets",
                              ctx.fit.compared.empty() ? 0 : ImGuiTreeNodeFlags_DefaultOpen))
    compare_section(ctx);
  if (ImGui::CollapsingHeader("Display")) {
    ViewSettings& s = ctx.viewport.settings[static_cast<int>(Workspace::Fit)];
    const char* modes[] = {"uniform", "root-to-tip", "direction", "stored"};
    int mode = static_cast<int>(s.strand_color);
    if (ImGui::Combo("Strand colour", &mode, modes, 4))
      s.strand_color = static_cast<StrandColorMode>(mode);
    ImGui::TextWrapped(
        "Direction colour shows each strand's projected angle as hue, in the orientation-map "
        "convention (0 = vertical).");
  }
  end_workspace_panel();
}

namespace {

// The compared sets' error images in a row along the top of the viewport, each captioned.
void draw_compared_overlay(FitPanelContext& ctx, ImVec2 origin, float width) {
  const FitViewState& st = ctx.fit;
  const float n = static_cast<float>(st.scores.size());
  // Together at most half the viewport's width, so the sets stay visible beside them.
  const float w = std::min(200.f, 0.5f * width / n - 8);
  ImDrawList* draw = ImGui::GetWindowDrawList();
  for (std::size_t i = 0; i < st.scores.size(); ++i) {
    const FitSetScore& s = st.scores[i];
    const Image8& image = s.score.error_image;
    if (image.pixels.empty()) continue;
    const std::uintptr_t texture =
        ctx.engine.image_texture("fit-compare-" + std::to_string(i), image, s.image_version);
    const float h = w * static_cast<float>(image.height) / static_cast<float>(image.width);
    const ImVec2 a(origin.x + width - (n - static_cast<float>(i)) * (w + 8), origin.y + 26);
    const ImVec2 b(a.x + w, a.y + h);
    draw->AddImage(reinterpret_cast<ImTextureID>(texture), a, b);
    const Eigen::Vector3f c = compared_set_color(i);
    draw->AddRect(a, b, IM_COL32(c.x() * 255, c.y() * 255, c.z() * 255, 255), 0, 0, 2);
    char caption[96];
    // The name is in the table, in the frame's colour; the caption fits under a small inset.
    std::snprintf(caption, sizeof(caption), "%.1f deg", s.score.mean_error_degrees);
    draw->AddText(ImVec2(a.x, b.y + 4), IM_COL32(230, 230, 230, 220), caption);
  }
}

}  // namespace

void draw_fit_overlay(FitPanelContext& ctx, ImVec2 origin, float width) {
  const FitViewState& st = ctx.fit;
  if (!st.show_error_image) return;
  if (!st.scores.empty() && !st.running) {
    draw_compared_overlay(ctx, origin, width);
    return;
  }
  if (!st.run) return;
  const FitRun& run = *st.run;
  std::lock_guard<std::mutex> lock(run.mutex);
  if (run.error_image.pixels.empty()) return;
  const std::uintptr_t texture =
      ctx.engine.image_texture("fit-error", run.error_image, run.error_version);
  // An inset in the top-right corner of the viewport, a third of its width at most.
  const float w = std::min(280.f, width / 3.f);
  const float h = w * static_cast<float>(run.error_image.height) /
                  static_cast<float>(std::max(1, run.error_image.width));
  const ImVec2 a(origin.x + width - w - 8, origin.y + 26), b(a.x + w, a.y + h);
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddImage(reinterpret_cast<ImTextureID>(texture), a, b);
  draw->AddRect(a, b, IM_COL32(200, 200, 200, 160));
  char caption[96];
  std::snprintf(caption, sizeof(caption), "view %d, iteration %d: mean error %.1f deg",
                run.error_view, run.latest_iteration, run.error_mean_degrees);
  const float tw = ImGui::CalcTextSize(caption).x;
  draw->AddText(ImVec2(b.x - tw, b.y + 4), IM_COL32(230, 230, 230, 220), caption);
}

}  // namespace ss
