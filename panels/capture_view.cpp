// Capture workspace: the cameras of the scene's rig, the camera picture and its layers, and the
// orientation maps.
#include "core/capture/capture_scene.hpp"
#include "panels/capture_panel.hpp"
#include "panels/panels.hpp"

namespace ss {

namespace {

// Orientation maps for every photograph and the capture's head, each a job.
void maps_and_head_section(CapturePanelContext& ctx, bool with_maps) {
  const CaptureViewState& st = ctx.capture;
  ImGui::Separator();
  ImGui::TextUnformatted("Orientation maps");
  ImGui::TextWrapped("180 Gabor filters per photograph (Neural Haircut), inside the hair mask.");
  ImGui::BeginDisabled(st.computing_maps);
  if (ImGui::Button(with_maps ? "Recompute orientation maps" : "Compute orientation maps"))
    ctx.commands.compute_orientation_maps();
  ImGui::EndDisabled();
  if (st.computing_maps) ImGui::TextDisabled("computing (see the status bar)...");

  ImGui::Separator();
  ImGui::TextUnformatted("Head and scalp");
  ImGui::TextWrapped(
      "head.obj aligned to the masks' visual hull, else the template bust fitted to it; the "
      "scalp from the hair masks.");
  if (ImGui::Button("Find head")) ctx.commands.find_head();
}

}  // namespace

void draw_capture_view(CapturePanelContext& ctx, const Rect& rect) {
  begin_workspace_panel("Capture", rect);
  CaptureViewState& st = ctx.capture;
  if (ImGui::Button("Open capture folder..."))
    open_folder_dialog(
        ctx.file_dialog, "Open a capture folder (images/, masks/, sparse/0/)",
        [&cmd = ctx.commands](const std::filesystem::path& p) { cmd.open_capture(p); });
  const Node* rig_node = ctx.scene.first_of_kind(NodeKind::CameraRig);
  const auto rig = rig_node ? rig_node->as<CameraRigData>() : nullptr;
  if (!rig || rig->cameras.empty()) {
    ImGui::TextDisabled("No camera rig in the scene.");
    end_workspace_panel();
    return;
  }
  const int count = static_cast<int>(rig->cameras.size());
  st.camera = std::clamp(st.camera, 0, count - 1);
  int with_maps = 0;
  for (int i = 0; i < count; ++i)
    if (find_camera_layers(ctx.scene, rig_node->id, i).orientation) ++with_maps;

  ImGui::TextWrapped("%s: %d cameras, %d with orientation maps", rig_node->name.c_str(), count,
                     with_maps);
  if (ImGui::BeginListBox("##cameras", ImVec2(-1, std::min(150.f, rect.size.y * 0.3f)))) {
    for (int i = 0; i < count; ++i) {
      const Camera& c = rig->cameras[static_cast<std::size_t>(i)];
      const CameraLayers layers = find_camera_layers(ctx.scene, rig_node->id, i);
      char label[160];
      std::snprintf(label, sizeof(label), "%s  %dx%d%s%s%s", c.name.c_str(), c.width, c.height,
                    c.image_path.empty() ? "  (no image)" : "", layers.hair_mask ? "  mask" : "",
                    layers.orientation ? "  map" : "");
      if (ImGui::Selectable(label, st.camera == i, ImGuiSelectableFlags_AllowDoubleClick)) {
        st.camera = i;
        if (ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) st.image_view = true;
      }
    }
    ImGui::EndListBox();
  }
  if (ImGui::RadioButton("3D view", !st.image_view)) st.image_view = false;
  same_line_if_room("Camera image", ImGui::GetFrameHeight());
  if (ImGui::RadioButton("Camera image", st.image_view)) st.image_view = true;
  if (ImGui::Button("Look through this camera")) {
    st.image_view = false;
    ctx.viewport.rig_camera = st.camera;
  }
  same_line_if_room("Fit image");
  if (ImGui::Button("Fit image")) st.zoom = 0.f, st.centre = {-1.f, -1.f};

  ImGui::Separator();
  ImGui::TextUnformatted("Layers");
  CaptureLayerToggles& t = st.toggles;
  ImGui::Checkbox("Photograph", &t.photo);
  ImGui::SameLine(rect.size.x * 0.5f);
  ImGui::Checkbox("Hair mask", &t.hair_mask);
  ImGui::Checkbox("Orientation", &t.orientation);
  ImGui::SameLine(rect.size.x * 0.5f);
  ImGui::Checkbox("Variance", &t.variance);
  ImGui::Checkbox("Strands", &t.strands);
  ImGui::SameLine(rect.size.x * 0.5f);
  ImGui::Checkbox("Silhouette", &t.silhouette);
  ImGui::Checkbox("Orientation error", &t.error);
  ImGui::SetNextItemWidth(-1);
  ImGui::SliderFloat("##opacity", &t.opacity, 0.f, 1.f, "layer opacity %.2f");
  if (st.picture && st.picture->error_pixels > 0 && st.picture->camera == st.camera)
    ImGui::Text("Mean orientation error: %.1f deg (%zu px)", st.picture->mean_error_degrees,
                st.picture->error_pixels);

  maps_and_head_section(ctx, with_maps > 0);
  if (!st.problems.empty() &&
      ImGui::CollapsingHeader(("Problems (" + std::to_string(st.problems.size()) + ")").c_str())) {
    for (const std::string& p : st.problems) ImGui::TextWrapped("%s", p.c_str());
  }
  end_workspace_panel();
}

}  // namespace ss
