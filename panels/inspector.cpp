// Properties of the selected node: name, transform, visibility and a summary of its payload.
#include <cmath>
#include <cstring>
#include <string>

#include "panels/panels.hpp"

namespace ss {

namespace {

constexpr float kDegrees = 57.29577951308232f;

void strand_summary(const StrandSetData& s) {
  ImGui::Text("Strands: %zu", s.strand_count());
  ImGui::Text("Points: %zu  Segments: %zu", s.point_count(), s.segment_count());
  double total = 0, longest = 0;
  for (std::size_t k = 0; k < s.strand_count(); ++k) {
    double len = 0;
    for (std::uint32_t i = s.offsets[k]; i + 1 < s.offsets[k + 1]; ++i)
      len += (s.positions.row(i + 1) - s.positions.row(i)).norm();
    total += len;
    longest = std::max(longest, len);
  }
  if (s.strand_count() > 0)
    ImGui::Text("Length: mean %.1f mm, max %.1f mm", 1e3 * total / s.strand_count(), 1e3 * longest);
  ImGui::Text("Colours: %s  Thickness: %s", s.colors.rows() ? "per point" : "none",
              s.thickness.size() ? "per point" : "none");
}

void payload_summary(const Node& node) {
  if (auto mesh = node.as<MeshData>()) {
    ImGui::Text("Vertices: %zu  Faces: %zu", mesh->mesh.n_vertices(), mesh->mesh.n_faces());
    if (mesh->has_labels()) {
      for (RegionLabel l : {RegionLabel::Scalp, RegionLabel::Hair, RegionLabel::Body,
                            RegionLabel::Face, RegionLabel::Unlabelled})
        if (std::size_t n = mesh->count_label(l))
          ImGui::Text("  %s: %zu vertices", region_label_name(l), n);
    } else {
      ImGui::TextDisabled("No region labels");
    }
    if (!mesh->source_path.empty()) ImGui::TextWrapped("Source: %s", mesh->source_path.c_str());
  } else if (auto set = node.as<StrandSetData>()) {
    strand_summary(*set);
  } else if (auto guides = node.as<GuideSetData>()) {
    ImGui::Text("Guides bound to node %llu", static_cast<unsigned long long>(guides->mesh));
    strand_summary(guides->curves);
  } else if (auto rig = node.as<CameraRigData>()) {
    ImGui::Text("Cameras: %zu", rig->cameras.size());
    if (ImGui::BeginTable("cameras", 4,
                          ImGuiTableFlags_Borders | ImGuiTableFlags_ScrollY | ImGuiTableFlags_RowBg,
                          ImVec2(0, 200))) {
      ImGui::TableSetupColumn("Name");
      ImGui::TableSetupColumn("Model");
      ImGui::TableSetupColumn("Size");
      ImGui::TableSetupColumn("fx");
      ImGui::TableHeadersRow();
      for (const Camera& c : rig->cameras) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(c.name.c_str());
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(camera_model_name(c.model));
        ImGui::TableNextColumn();
        ImGui::Text("%dx%d", c.width, c.height);
        ImGui::TableNextColumn();
        ImGui::Text("%.1f", c.fx);
      }
      ImGui::EndTable();
    }
  } else if (auto layer = node.as<ImageLayerData>()) {
    ImGui::Text("%s, %dx%d, %d channels", image_semantic_name(layer->semantic), layer->width,
                layer->height, layer->channels);
    if (layer->camera_index >= 0) ImGui::Text("Camera %d", layer->camera_index);
  } else if (auto track = node.as<PoseTrackData>()) {
    ImGui::Text("Frames: %zu at %.2f fps", track->frame_count(), track->frames_per_second);
  }
}

}  // namespace

void draw_inspector(StudioContext& ctx, const Rect& rect) {
  begin_fixed_window("Inspector", rect);
  const auto selection = ctx.scene.selection();
  if (selection.empty()) {
    ImGui::TextDisabled("Nothing selected.");
    ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
    ImGui::TextWrapped("Click a node in the outliner or the viewport.");
    ImGui::PopStyleColor();
    ImGui::End();
    return;
  }
  if (selection.size() > 1) ImGui::Text("%zu nodes selected; showing the first.", selection.size());
  const NodeId id = selection.front();
  const Node& node = *ctx.scene.find(id);
  ImGui::PushID(static_cast<int>(id));

  char name[256];
  std::snprintf(name, sizeof(name), "%s", node.name.c_str());
  if (ImGui::InputText("Name", name, sizeof(name), ImGuiInputTextFlags_EnterReturnsTrue)) {
    ctx.undo.begin("Rename " + node.name);
    ctx.scene.set_name(id, name);
    ctx.undo.commit();
  }
  ImGui::Text("%s  #%llu  rev %llu", node_kind_name(node.kind), static_cast<unsigned long long>(id),
              static_cast<unsigned long long>(node.revision));
  bool visible = node.visible;
  if (ImGui::Checkbox("Visible", &visible)) {
    ctx.undo.begin(visible ? "Show" : "Hide");
    ctx.scene.set_visible(id, visible);
    ctx.undo.commit();
  }

  if (ImGui::CollapsingHeader("Transform", ImGuiTreeNodeFlags_DefaultOpen)) {
    draw_gizmo_options(ctx.viewport.gizmo);
    Transform t = node.local;
    const std::string key = "transform:" + std::to_string(id);
    float translation[3] = {t.translation.x(), t.translation.y(), t.translation.z()};
    const bool moved = ImGui::DragFloat3("Location (m)", translation, 0.001f, 0, 0, "%.4f");
    undo_begin_if_activated(ctx.undo, "Move", key);
    if (moved) {
      t.translation = {translation[0], translation[1], translation[2]};
      ctx.scene.set_transform(id, t);
    }
    undo_commit_if_deactivated(ctx.undo);
    const Eigen::Vector3f euler = t.rotation.toRotationMatrix().eulerAngles(0, 1, 2) * kDegrees;
    float rotation[3] = {euler.x(), euler.y(), euler.z()};
    const bool rotated = ImGui::DragFloat3("Rotation (deg)", rotation, 0.5f, 0, 0, "%.1f");
    undo_begin_if_activated(ctx.undo, "Rotate", key);
    if (rotated) {
      t.rotation = Eigen::AngleAxisf(rotation[0] / kDegrees, Eigen::Vector3f::UnitX()) *
                   Eigen::AngleAxisf(rotation[1] / kDegrees, Eigen::Vector3f::UnitY()) *
                   Eigen::AngleAxisf(rotation[2] / kDegrees, Eigen::Vector3f::UnitZ());
      ctx.scene.set_transform(id, t);
    }
    undo_commit_if_deactivated(ctx.undo);
    float scale[3] = {t.scale.x(), t.scale.y(), t.scale.z()};
    const bool scaled = ImGui::DragFloat3("Scale", scale, 0.005f, 1e-4f, 1e4f, "%.3f");
    undo_begin_if_activated(ctx.undo, "Scale", key);
    if (scaled) {
      t.scale = {scale[0], scale[1], scale[2]};
      ctx.scene.set_transform(id, t);
    }
    undo_commit_if_deactivated(ctx.undo);
  }
  if (ImGui::CollapsingHeader("Data", ImGuiTreeNodeFlags_DefaultOpen)) payload_summary(node);
  ImGui::PopID();
  ImGui::End();
}

}  // namespace ss
