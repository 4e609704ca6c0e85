// The import dialog: what the file holds and how it would be converted (guessed units and up axis
// with their reasons), the user's overrides and the kind to import as; Import issues the command.
#include <cstdio>

#include "panels/panels.hpp"

namespace ss {

void ImportDialogState::show(ImportPreview p) {
  preview = std::move(p);
  as = preview.detected;
  units = GuessedUnits;
  custom_scale = preview.guess.scale;
  up = GuessedUp;
  bind_mesh = 0;
  open = true;
}

ImportOptions ImportDialogState::options() const {
  ImportOptions o;
  o.as = as;
  switch (units) {
    case Metres:
      o.scale = 1.f;
      break;
    case Centimetres:
      o.scale = 0.01f;
      break;
    case Millimetres:
      o.scale = 0.001f;
      break;
    case CustomScale:
      o.scale = custom_scale;
      break;
    case GuessedUnits:
      break;
  }
  if (up != GuessedUp) o.up = up == ZUp ? 'z' : 'y';
  return o;
}

namespace {

void draw_detected(const ImportPreview& p) {
  ImGui::TextWrapped("%s", p.path.filename().string().c_str());
  ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
  ImGui::TextWrapped("%s", p.format.c_str());
  ImGui::PopStyleColor();
  ImGui::Text("Detected: %s", p.counts().c_str());
  for (const std::string& label : p.labels) ImGui::BulletText("%s", label.c_str());
  if (!p.guess.units_note.empty()) ImGui::TextWrapped("Guessed %s", p.guess.units_note.c_str());
  if (!p.guess.up_note.empty()) ImGui::TextWrapped("Guessed %s", p.guess.up_note.c_str());
  ImGui::Text("Size after the guess: %.3g m across", p.diagonal_m);
}

void draw_choices(StudioContext& ctx, ImportDialogState& st) {
  int units = st.units;
  ImGui::Combo("Units", &units, "Guessed\0Metres\0Centimetres\0Millimetres\0Custom scale\0");
  st.units = static_cast<ImportDialogState::Units>(units);
  if (st.units == ImportDialogState::CustomScale)
    ImGui::InputFloat("Scale to metres", &st.custom_scale, 0, 0, "%.6g");
  int up = st.up;
  ImGui::Combo("Up axis", &up, "Guessed\0Y\0Z (rotated to y up)\0");
  st.up = static_cast<ImportDialogState::Up>(up);
  int as = static_cast<int>(st.as);
  ImGui::Combo("Import as", &as, "Mesh\0Strands\0Guides (bound to a mesh)\0");
  st.as = static_cast<ImportKind>(as);
  if (st.as != ImportKind::Guides) return;
  const Node* chosen = st.bind_mesh ? ctx.scene.find(st.bind_mesh) : nullptr;
  if (ImGui::BeginCombo("Bind to", chosen ? chosen->name.c_str() : "Nearest mesh")) {
    if (ImGui::Selectable("Nearest mesh", st.bind_mesh == 0)) st.bind_mesh = 0;
    for (NodeId id : ctx.scene.nodes_of_kind(NodeKind::Mesh)) {
      const Node& n = *ctx.scene.find(id);
      ImGui::PushID(static_cast<int>(id));
      if (ImGui::Selectable(n.name.c_str(), st.bind_mesh == id)) st.bind_mesh = id;
      ImGui::PopID();
    }
    ImGui::EndCombo();
  }
  if (ctx.scene.nodes_of_kind(NodeKind::Mesh).empty())
    ImGui::TextColored(ImVec4(1, 0.6f, 0.3f, 1), "The scene has no mesh to bind the roots to.");
}

}  // namespace

void draw_import_dialog(StudioContext& ctx) {
  ImportDialogState& st = ctx.import_dialog;
  if (!st.open) return;
  const char* popup = "Import";
  if (!ImGui::IsPopupOpen(popup)) ImGui::OpenPopup(popup);
  ImGui::SetNextWindowSize(ImVec2(460.f * ImGui::GetIO().FontGlobalScale, 0));
  if (!ImGui::BeginPopupModal(popup, nullptr, ImGuiWindowFlags_NoResize)) return;
  draw_detected(st.preview);
  ImGui::Separator();
  draw_choices(ctx, st);
  ImGui::Separator();
  if (ImGui::Button("Import", ImVec2(100, 0))) {
    ctx.commands.import_file(st.preview.path, st.options(), st.bind_mesh);
    st.open = false;
    ImGui::CloseCurrentPopup();
  }
  ImGui::SameLine();
  if (ImGui::Button("Cancel", ImVec2(100, 0)) ||
      ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape))) {
    st.open = false;
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

}  // namespace ss
