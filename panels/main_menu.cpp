// The menu bar (File, Edit, View, Help) and the workspace bar below it.
#include "panels/panels.hpp"

namespace ss {

namespace {

// The chord of the studio's shortcut `id`, as a menu item shows it (the table is the only list).
const char* hint(const StudioContext& ctx, const char* id) {
  static std::string text;
  text = chord_of(ctx.shortcuts, id);
  return text.c_str();
}

void view_menu(StudioContext& ctx) {
  ViewSettings& s = ctx.viewport.settings[static_cast<int>(ctx.workspace)];
  if (ImGui::BeginMenu("Strands")) {
    for (StrandStyle style :
         {StrandStyle::Lines, StrandStyle::Ribbons, StrandStyle::Points, StrandStyle::Gaussians})
      if (ImGui::MenuItem(strand_style_name(style), nullptr, s.strand_style == style))
        s.strand_style = style;
    // Only the Gaussians style splats, so the filter means nothing for the others.
    ImGui::MenuItem("Mip filter", nullptr, &s.mip_filter, s.strand_style == StrandStyle::Gaussians);
    ImGui::Separator();
    for (StrandColorMode mode : {StrandColorMode::Uniform, StrandColorMode::RootToTip,
                                 StrandColorMode::Direction, StrandColorMode::Stored})
      if (ImGui::MenuItem(strand_color_mode_name(mode), nullptr, s.strand_color == mode))
        s.strand_color = mode;
    ImGui::EndMenu();
  }
  ImGui::MenuItem("Mesh wireframe", nullptr, &s.mesh_wireframe);
  ImGui::MenuItem("Mesh label colours", nullptr, &s.mesh_label_colors);
  ImGui::MenuItem("Guides", nullptr, &s.show_guides);
  ImGui::MenuItem("Cameras", nullptr, &s.show_cameras);
  ImGui::MenuItem("Grid", nullptr, &s.show_grid);
  ImGui::MenuItem("Axes", nullptr, &s.show_axes);
  ImGui::Separator();
  float scale = ctx.commands.ui_scale();
  ImGui::SetNextItemWidth(120.f * ImGui::GetIO().FontGlobalScale);
  if (ImGui::SliderFloat("UI scale", &scale, 0.5f, 3.f, "%.2fx")) ctx.commands.set_ui_scale(scale);
  ImGui::Separator();
  if (ImGui::MenuItem("Frame selection", hint(ctx, "frame-selection")))
    ctx.commands.frame_selection();
  if (ImGui::MenuItem("Frame all", hint(ctx, "frame-all"))) ctx.commands.frame_all();
  if (ImGui::BeginMenu("Look through camera")) {
    if (ImGui::MenuItem("Free orbit", nullptr, ctx.viewport.rig_camera < 0))
      ctx.viewport.rig_camera = -1;
    if (const Node* rig_node = ctx.scene.first_of_kind(NodeKind::CameraRig)) {
      const auto rig = rig_node->as<CameraRigData>();
      for (int i = 0; rig && i < static_cast<int>(rig->cameras.size()); ++i)
        if (ImGui::MenuItem(rig->cameras[i].name.c_str(), nullptr, ctx.viewport.rig_camera == i))
          ctx.viewport.rig_camera = i;
    }
    ImGui::EndMenu();
  }
}

// File > Export: one entry per preset (the destination's units and up axis), each a file dialog
// for .glb, .gltf or .usda.
void export_menu(StudioContext& ctx) {
  if (!ImGui::BeginMenu("Export")) return;
  for (const ExportPreset& preset : export_presets()) {
    const std::string label = preset.description + "...";
    if (ImGui::MenuItem(label.c_str()))
      open_export_file_dialog(ctx.file_dialog, "Export for " + preset.description,
                              [&cmd = ctx.commands, preset](const std::filesystem::path& p) {
                                cmd.export_scene(p, preset);
                              });
  }
  ImGui::EndMenu();
}

}  // namespace

float draw_main_menu(StudioContext& ctx) {
  float height = 0;
  if (!ImGui::BeginMainMenuBar()) return height;
  height = ImGui::GetWindowSize().y;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("New", hint(ctx, "new"))) ctx.commands.new_scene();
    if (ImGui::MenuItem("Open...", hint(ctx, "open")))
      open_file_dialog(
          ctx.file_dialog, "Open project", false, ".ssproj",
          [&cmd = ctx.commands](const std::filesystem::path& p) { cmd.open_project(p); });
    if (ImGui::MenuItem("Open capture..."))
      open_folder_dialog(
          ctx.file_dialog, "Open a capture folder (images/, masks/, sparse/0/)",
          [&cmd = ctx.commands](const std::filesystem::path& p) { cmd.open_capture(p); });
    if (ImGui::MenuItem("Import..."))
      open_import_file_dialog(
          ctx.file_dialog,
          [&cmd = ctx.commands](const std::filesystem::path& p) { cmd.request_import({p}); });
    const bool has_path = !ctx.commands.project_path().empty();
    if (ImGui::MenuItem("Save", hint(ctx, "save"))) {
      if (has_path)
        ctx.commands.save_project(ctx.commands.project_path());
      else
        open_file_dialog(
            ctx.file_dialog, "Save project", true, ".ssproj",
            [&cmd = ctx.commands](const std::filesystem::path& p) { cmd.save_project(p); });
    }
    if (ImGui::MenuItem("Save As...", hint(ctx, "save-as")))
      open_file_dialog(
          ctx.file_dialog, "Save project", true, ".ssproj",
          [&cmd = ctx.commands](const std::filesystem::path& p) { cmd.save_project(p); });
    for (WorkspaceModule* module : ctx.workspaces) module->draw_file_menu();
    export_menu(ctx);
    if (ImGui::BeginMenu("Demo scene")) {
      for (const char* preset : {"straight", "wavy", "curly"})
        if (ImGui::MenuItem(preset)) ctx.commands.load_demo(preset);
      ImGui::EndMenu();
    }
    ImGui::Separator();
    if (ImGui::MenuItem("Quit", hint(ctx, "quit"))) ctx.commands.request_quit();
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Edit")) {
    const std::string undo = "Undo " + ctx.undo.undo_label();
    const std::string redo = "Redo " + ctx.undo.redo_label();
    if (ImGui::MenuItem(undo.c_str(), hint(ctx, "undo"), false, ctx.undo.can_undo()))
      ctx.undo.undo();
    if (ImGui::MenuItem(redo.c_str(), hint(ctx, "redo"), false, ctx.undo.can_redo()))
      ctx.undo.redo();
    ImGui::Separator();
    if (ImGui::MenuItem("Delete selected", hint(ctx, "delete"), false,
                        !ctx.scene.selection().empty()))
      ctx.commands.delete_selection();
    if (ImGui::MenuItem("Select none")) ctx.scene.select_only(0);
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    view_menu(ctx);
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Help")) {
    ImGui::MenuItem("Shortcuts", hint(ctx, "help"), &ctx.viewport.show_help);
    ImGui::EndMenu();
  }
  ImGui::EndMainMenuBar();
  return height;
}

void draw_workspace_bar(StudioContext& ctx, const Rect& rect) {
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(6, 4));
  begin_fixed_window("##workspaces", rect,
                     ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar);
  const float width = 90.f * ImGui::GetIO().FontGlobalScale;
  for (WorkspaceModule* module : ctx.workspaces) {
    const WorkspaceInfo& info = module->info();
    const bool active = ctx.workspace == info.id;
    if (active)
      ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyleColorVec4(ImGuiCol_ButtonActive));
    if (ImGui::Button(info.name, ImVec2(width, 0))) ctx.commands.set_workspace(info.id);
    if (active) ImGui::PopStyleColor();
    ImGui::SameLine();
  }
  ImGui::End();
  ImGui::PopStyleVar();
}

}  // namespace ss
