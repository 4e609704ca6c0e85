// Groom workspace: guide tools, edits of the selected guide, the scalp, and the fibres the guides
// drive (regenerated live by the studio after every edit).
#include "core/groom/guide_edit.hpp"
#include "panels/groom_panel.hpp"
#include "panels/panels.hpp"

namespace ss {

namespace {

struct GuideTarget {
  NodeId id = 0;
  std::shared_ptr<const GuideSetData> guides;
};

GuideTarget first_guides(const Scene& scene) {
  const Node* node = scene.first_of_kind(NodeKind::GuideSet);
  if (!node) return {};
  return {node->id, node->as<GuideSetData>()};
}

}  // namespace

void apply_guide_op(GroomPanelContext& ctx, GuideOp op) {
  GroomViewState& st = ctx.groom;
  const GuideTarget t = first_guides(ctx.scene);
  if (!t.guides) return;
  const std::size_t count = t.guides->curves.strand_count();
  const bool needs_guide = op != GuideOp::MirrorAll;
  if (needs_guide && (st.guide < 0 || static_cast<std::size_t>(st.guide) >= count)) return;
  const auto g = static_cast<std::size_t>(std::max(st.guide, 0));
  GuideSetData next;
  const char* label = "";
  const groom::Polyline curve = groom::guide_curve(*t.guides, g);
  switch (op) {
    case GuideOp::Resample:
      next = groom::with_guide_replaced(*t.guides, g, groom::resample_polyline(curve, st.points));
      label = "Resample guide";
      break;
    case GuideOp::Smooth:
      next = groom::with_guide_replaced(
          *t.guides, g, groom::smooth_polyline(curve, st.smooth_passes, st.smooth_strength));
      label = "Smooth guide";
      break;
    case GuideOp::Cut:
      next = groom::with_guide_replaced(*t.guides, g, groom::cut_polyline(curve, st.cut_fraction));
      label = "Cut guide";
      break;
    case GuideOp::Extend:
      next =
          groom::with_guide_replaced(*t.guides, g, groom::extend_polyline(curve, st.extend_length));
      label = "Extend guide";
      break;
    case GuideOp::Mirror:
    case GuideOp::MirrorAll: {
      sync_groom_surfaces(ctx);
      if (!st.scalp || st.scalp->empty()) {
        ctx.commands.post(Message::Warning, "mirror: no scalp to root mirrored guides on");
        return;
      }
      std::vector<std::size_t> which;
      if (op == GuideOp::Mirror)
        which = {g};
      else
        for (std::size_t i = 0; i < count; ++i) which.push_back(i);
      next = groom::with_guides_mirrored(*t.guides, which, *st.scalp);
      label = op == GuideOp::Mirror ? "Mirror guide" : "Mirror all guides";
      break;
    }
    case GuideOp::Delete:
      next = groom::with_guides_removed(*t.guides, {g});
      label = "Delete guide";
      st.guide = st.point = -1;
      break;
  }
  ctx.undo.begin(label);
  ctx.scene.set_payload(t.id, std::make_shared<const GuideSetData>(std::move(next)));
  ctx.undo.commit();
}

namespace {

// "Resample (R)": a button's text with the chord of its shortcut, read from the module's table.
std::string keyed(const GroomPanelContext& ctx, const char* text, const char* shortcut) {
  const std::string chord = chord_of(ctx.shortcuts, shortcut);
  return chord.empty() ? std::string(text) : std::string(text) + " (" + chord + ")";
}

bool keyed_button(const GroomPanelContext& ctx, const char* text, const char* shortcut) {
  return ImGui::Button(keyed(ctx, text, shortcut).c_str());
}

void tool_button(GroomPanelContext& ctx, GroomTool tool, const char* shortcut) {
  const bool on = ctx.groom.tool == tool;
  if (on) ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyleColorVec4(ImGuiCol_ButtonActive));
  if (keyed_button(ctx, groom_tool_name(tool), shortcut)) ctx.groom.tool = tool;
  if (on) ImGui::PopStyleColor();
}

}  // namespace

void draw_groom_view(GroomPanelContext& ctx, const Rect& rect) {
  begin_workspace_panel("Groom", rect);
  GroomViewState& st = ctx.groom;
  tool_button(ctx, GroomTool::Select, "groom.select");
  same_line_if_room(keyed(ctx, groom_tool_name(GroomTool::Draw), "groom.draw").c_str());
  tool_button(ctx, GroomTool::Draw, "groom.draw");
  tool_button(ctx, GroomTool::Move, "groom.move");
  same_line_if_room(keyed(ctx, groom_tool_name(GroomTool::PaintScalp), "groom.scalp").c_str());
  tool_button(ctx, GroomTool::PaintScalp, "groom.scalp");
  ImGui::SetNextItemWidth(rect.size.x * 0.45f);
  float offset_mm = st.offset * 1e3f;
  if (ImGui::DragFloat("offset (mm)", &offset_mm, 0.1f, 0.f, 30.f, "%.1f"))
    st.offset = offset_mm * 1e-3f;
  ImGui::SetNextItemWidth(rect.size.x * 0.45f);
  ImGui::SliderInt("points", &st.points, 4, 100);
  ImGui::Checkbox("Symmetric (mirror new guides)", &st.symmetric);
  if (st.tool == GroomTool::PaintScalp) {
    float radius_mm = st.brush_radius * 1e3f;
    ImGui::SetNextItemWidth(rect.size.x * 0.45f);
    if (ImGui::SliderFloat("brush (mm)", &radius_mm, 2.f, 60.f, "%.0f"))
      st.brush_radius = radius_mm * 1e-3f;
    ImGui::SameLine();
    ImGui::Checkbox("erase", &st.brush_erase);
  }

  const GuideTarget t = first_guides(ctx.scene);
  const std::size_t count = t.guides ? t.guides->curves.strand_count() : 0;
  if (st.guide >= static_cast<int>(count)) st.guide = st.point = -1;
  ImGui::Separator();
  ImGui::Text("%zu guides", count);
  if (t.guides) {
    const std::string mirror_all = keyed(ctx, "Mirror all", "groom.mirror-all");
    same_line_if_room(mirror_all.c_str());
    if (ImGui::SmallButton(mirror_all.c_str())) apply_guide_op(ctx, GuideOp::MirrorAll);
  }
  if (st.guide >= 0 && t.guides) {
    ImGui::Text("Guide %d, %u points%s", st.guide,
                t.guides->curves.strand_size(static_cast<std::size_t>(st.guide)),
                st.point >= 0 ? (", point " + std::to_string(st.point)).c_str() : "");
    if (keyed_button(ctx, "Resample", "groom.resample")) apply_guide_op(ctx, GuideOp::Resample);
    ImGui::SameLine();
    if (keyed_button(ctx, "Smooth", "groom.smooth")) apply_guide_op(ctx, GuideOp::Smooth);
    ImGui::SameLine();
    if (keyed_button(ctx, "Mirror", "groom.mirror")) apply_guide_op(ctx, GuideOp::Mirror);
    if (ImGui::Button("Cut")) apply_guide_op(ctx, GuideOp::Cut);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(rect.size.x * 0.3f);
    ImGui::SliderFloat("##cut", &st.cut_fraction, 0.1f, 0.95f, "keep %.2f");
    if (ImGui::Button("Extend")) apply_guide_op(ctx, GuideOp::Extend);
    ImGui::SameLine();
    float extend_mm = st.extend_length * 1e3f;
    ImGui::SetNextItemWidth(rect.size.x * 0.3f);
    if (ImGui::SliderFloat("##extend", &extend_mm, 1.f, 100.f, "+%.0f mm"))
      st.extend_length = extend_mm * 1e-3f;
    if (keyed_button(ctx, "Delete", "groom.delete")) apply_guide_op(ctx, GuideOp::Delete);
    if (t.guides && st.guide >= 0) {
      ImGui::SameLine();
      const auto g = static_cast<Eigen::Index>(st.guide);
      float color[3] = {0.9f, 0.7f, 0.2f};
      if (t.guides->guide_colors.rows() > g)
        for (int c = 0; c < 3; ++c) color[c] = t.guides->guide_colors(g, c);
      if (ImGui::ColorEdit3("##colour", color, ImGuiColorEditFlags_NoInputs)) {
        if (!ctx.undo.in_step()) ctx.undo.begin("Guide colour", "guide-colour");
        ctx.scene.set_payload(t.id, std::make_shared<const GuideSetData>(groom::with_guide_color(
                                        *t.guides, static_cast<std::size_t>(st.guide),
                                        Eigen::Vector3f(color[0], color[1], color[2]))));
      }
      undo_commit_if_deactivated(ctx.undo);
    }
  } else {
    ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
    ImGui::TextWrapped("%s: click a guide point to select it.",
                       keyed(ctx, "Move tool", "groom.move").c_str());
    ImGui::PopStyleColor();
  }

  ImGui::Separator();
  ImGui::TextUnformatted("Fibres");
  if (ImGui::Button(st.fibres_node ? "Regrow fibres" : "Generate fibres")) {
    ctx.commands.generate_fibres();
  }
  same_line_if_room("Rebuild hair surface");
  ImGui::BeginDisabled(st.building_volume);
  if (ImGui::Button(st.volume ? "Rebuild hair surface" : "Build hair surface"))
    ctx.commands.build_hair_surface();
  ImGui::EndDisabled();
  ImGui::Checkbox("Live", &st.fibres_live);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(rect.size.x * 0.45f);
  ImGui::DragInt("count", &st.fibre_count, 100.f, 100, 200000);
  ImGui::SetNextItemWidth(rect.size.x * 0.6f);
  if (ImGui::BeginCombo("weights", groom::fibre_weighting_name(st.binding.weighting))) {
    for (groom::FibreWeighting w : groom::kFibreWeightings)
      if (ImGui::Selectable(groom::fibre_weighting_name(w), w == st.binding.weighting))
        st.binding.weighting = w;
    ImGui::EndCombo();
  }
  ImGui::SetNextItemWidth(rect.size.x * 0.45f);
  ImGui::SliderFloat("clump", &st.fibres.clump, 0.f, 1.f);
  float frizz_mm = st.fibres.frizz * 1e3f;
  ImGui::SetNextItemWidth(rect.size.x * 0.45f);
  if (ImGui::SliderFloat("frizz (mm)", &frizz_mm, 0.f, 20.f, "%.1f"))
    st.fibres.frizz = frizz_mm * 1e-3f;
  ImGui::SetNextItemWidth(rect.size.x * 0.45f);
  ImGui::SliderFloat("length var.", &st.fibres.length_variation, 0.f, 0.9f);
  int seed = static_cast<int>(st.fibres.seed);
  ImGui::SetNextItemWidth(rect.size.x * 0.45f);
  if (ImGui::InputInt("seed", &seed))
    st.fibres.seed = static_cast<std::uint64_t>(std::max(seed, 0));
  if (st.regenerating)
    ImGui::TextDisabled("regenerating...");
  else if (st.last_fibre_ms > 0)
    ImGui::TextDisabled("last regeneration %.0f ms", st.last_fibre_ms);

  ImGui::Separator();
  ViewSettings& s = ctx.viewport.settings[static_cast<int>(Workspace::Groom)];
  ImGui::Checkbox("Scalp and region colours", &s.mesh_label_colors);
  ImGui::Checkbox("Show guides", &s.show_guides);
  end_workspace_panel();
}

}  // namespace ss
