// The camera picture of the Capture workspace: the composed layers of one camera drawn in the
// viewport with zoom down to single pixels, pan, and a readout of every plane under the cursor.
#include <cmath>
#include <cstring>
#include <optional>
#include <string>

#include "core/capture/capture_scene.hpp"
#include "panels/capture_panel.hpp"
#include "panels/panels.hpp"

namespace ss {

namespace {

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) h = (h ^ ((v >> (8 * i)) & 0xff)) * 0x100000001b3ull;
  return h;
}

std::uint64_t payload_key(const Node& node) {
  return std::visit(
      [](const auto& p) -> std::uint64_t {
        if constexpr (std::is_same_v<std::decay_t<decltype(p)>, std::monostate>)
          return 0;
        else
          return reinterpret_cast<std::uintptr_t>(p.get());
      },
      node.payload);
}

}  // namespace

const Camera* capture_camera(const Scene& scene, int camera, NodeId* rig_id) {
  const Node* rig_node = scene.first_of_kind(NodeKind::CameraRig);
  if (!rig_node) return nullptr;
  auto rig = rig_node->as<CameraRigData>();
  if (!rig || camera < 0 || camera >= static_cast<int>(rig->cameras.size())) return nullptr;
  if (rig_id) *rig_id = rig_node->id;
  return &rig->cameras[static_cast<std::size_t>(camera)];
}

std::uint64_t capture_picture_key(const Scene& scene, const CaptureViewState& state) {
  NodeId rig = 0;
  const Camera* camera = capture_camera(scene, state.camera, &rig);
  if (!camera) return 0;
  std::uint64_t h = 0xcbf29ce484222325ull;
  h = mix(h, payload_key(*scene.find(rig)));
  h = mix(h, static_cast<std::uint64_t>(state.camera));
  const CaptureLayerToggles& t = state.toggles;
  std::uint64_t bits = 0;
  for (bool b : {t.photo, t.hair_mask, t.orientation, t.variance, t.strands, t.silhouette, t.error})
    bits = bits * 2 + (b ? 1 : 0);
  h = mix(h, bits);
  std::uint32_t opacity;
  std::memcpy(&opacity, &t.opacity, sizeof opacity);
  h = mix(h, opacity);
  const CameraLayers layers = find_camera_layers(scene, rig, state.camera);
  for (const auto* p : {layers.hair_mask.get(), layers.body_mask.get(), layers.orientation.get(),
                        layers.variance.get()})
    h = mix(h, reinterpret_cast<std::uintptr_t>(p));
  // Strands and meshes matter only to the layers that project them.
  if (t.strands || t.error || t.silhouette)
    for (NodeId id : scene.order()) {
      const Node& node = *scene.find(id);
      if ((node.kind == NodeKind::StrandSet || node.kind == NodeKind::Mesh) && node.visible) {
        h = mix(h, payload_key(node));
        h = mix(h, node.revision);
      }
    }
  return h;
}

namespace {

// Where the camera's image is on screen: the viewport area, the zoom (screen pixels per image
// pixel) and the image point at the area's centre.
struct ImageFrame {
  ImVec2 origin;
  float w = 1, h = 1;
  float zoom = 1;
  Eigen::Vector2f centre;
  Eigen::Vector2f to_image(ImVec2 screen) const {
    return {centre.x() + (screen.x - origin.x - w * 0.5f) / zoom,
            centre.y() + (screen.y - origin.y - h * 0.5f) / zoom};
  }
  ImVec2 top_left() const {
    return {origin.x + w * 0.5f - centre.x() * zoom, origin.y + h * 0.5f - centre.y() * zoom};
  }
};

// The wheel zooms about the cursor (the image point under it stays put), a drag pans, a double
// click fits the image again; the view is kept in the state.
void pan_and_zoom(CaptureViewState& st, ImageFrame& f, float fit, bool hovered) {
  const ImGuiIO& io = ImGui::GetIO();
  if (hovered && io.MouseWheel != 0.f) {
    const Eigen::Vector2f before = f.to_image(io.MousePos);
    f.zoom = std::clamp(f.zoom * std::pow(1.25f, io.MouseWheel), fit * 0.25f, 64.f);
    f.centre = before - Eigen::Vector2f(io.MousePos.x - f.origin.x - f.w * 0.5f,
                                        io.MousePos.y - f.origin.y - f.h * 0.5f) /
                            f.zoom;
    st.zoom = f.zoom;
    st.centre = f.centre;
  }
  if (ImGui::IsItemActive() && (io.MouseDelta.x != 0.f || io.MouseDelta.y != 0.f)) {
    f.centre -= Eigen::Vector2f(io.MouseDelta.x, io.MouseDelta.y) / f.zoom;
    st.zoom = f.zoom;
    st.centre = f.centre;
  }
  if (hovered && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left))
    st.zoom = 0.f, st.centre = {-1, -1};
}

void draw_picture(CapturePanelContext& ctx, const Camera& camera, const ImageFrame& f) {
  const CaptureViewState& st = ctx.capture;
  const auto& picture = st.picture;
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 top_left = f.top_left();
  const ImVec2 bottom_right(top_left.x + camera.width * f.zoom,
                            top_left.y + camera.height * f.zoom);
  draw->PushClipRect(f.origin, ImVec2(f.origin.x + f.w, f.origin.y + f.h), true);
  if (picture && picture->camera == st.camera && picture->picture.width == camera.width &&
      picture->picture.height == camera.height) {
    const std::uintptr_t tex =
        ctx.engine.image_texture("capture-picture", picture->picture, st.picture_version);
    if (tex) draw->AddImage(reinterpret_cast<ImTextureID>(tex), top_left, bottom_right);
  }
  draw->AddRect(top_left, bottom_right, IM_COL32(120, 120, 130, 255));
  draw->PopClipRect();
}

// The camera's name, size and zoom, the mean orientation error and what could not be shown.
void draw_captions(const CaptureViewState& st, const Camera& camera, const ImageFrame& f) {
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const auto& picture = st.picture;
  char line[256];
  std::snprintf(line, sizeof(line), "%s  %dx%d  %.0f%%%s", camera.name.c_str(), camera.width,
                camera.height, f.zoom * 100.f, st.composing ? "  (updating)" : "");
  draw->AddText(ImVec2(f.origin.x + 8, f.origin.y + 6), IM_COL32(230, 230, 230, 220), line);
  if (picture && picture->error_pixels > 0 && st.toggles.error) {
    std::snprintf(line, sizeof(line), "mean orientation error %.1f deg over %zu mask pixels",
                  picture->mean_error_degrees, picture->error_pixels);
    draw->AddText(ImVec2(f.origin.x + 8, f.origin.y + 24), IM_COL32(230, 230, 230, 220), line);
  }
  if (picture && !picture->problem.empty())
    draw->AddText(ImVec2(f.origin.x + 8, f.origin.y + 42), IM_COL32(255, 150, 120, 230),
                  picture->problem.c_str());
}

// The planes under pixel (px, py) as lines of text; nothing outside the image.
std::optional<std::string> pixel_readout(const CapturePanelContext& ctx, const Camera& camera,
                                         int px, int py) {
  const CaptureViewState& st = ctx.capture;
  const auto& picture = st.picture;
  NodeId rig = 0;
  capture_camera(ctx.scene, st.camera, &rig);
  const CameraLayers layers = find_camera_layers(ctx.scene, rig, st.camera);
  CaptureViewPlanes planes;
  planes.width = camera.width;
  planes.height = camera.height;
  planes.hair_mask = layers.hair_mask.get();
  planes.orientation = layers.orientation.get();
  planes.variance = layers.variance.get();
  if (picture && picture->camera == st.camera) {
    planes.photo = picture->photo.get();
    if (!picture->strand_angle.empty()) planes.strand_angle = &picture->strand_angle;
    if (!picture->orientation_error.empty()) planes.orientation_error = &picture->orientation_error;
  }
  const auto r = read_capture_pixel(planes, px, py);
  if (!r) return std::nullopt;
  std::string text = "pixel " + std::to_string(r->x) + ", " + std::to_string(r->y);
  char buf[96];
  if (r->rgb) {
    std::snprintf(buf, sizeof(buf), "\nRGB %.0f %.0f %.0f", r->rgb->x(), r->rgb->y(), r->rgb->z());
    text += buf;
  }
  if (r->mask) text += *r->mask > 0.5f ? "\nhair mask: in" : "\nhair mask: out";
  if (r->bin_degrees) text += "\norientation bin " + std::to_string(*r->bin_degrees) + " deg";
  if (r->variance) {
    std::snprintf(buf, sizeof(buf), "\nvariance %.4g rad^2   confidence %.4g", *r->variance,
                  *r->confidence);
    text += buf;
  }
  if (r->strand_degrees) {
    std::snprintf(buf, sizeof(buf), "\nstrand direction %.1f deg", *r->strand_degrees);
    text += buf;
  }
  if (r->error_degrees) {
    std::snprintf(buf, sizeof(buf), "\norientation error %.1f deg", *r->error_degrees);
    text += buf;
  }
  return text;
}

void draw_pixel_readout(const CapturePanelContext& ctx, const Camera& camera, const ImageFrame& f) {
  const Eigen::Vector2f p = f.to_image(ImGui::GetIO().MousePos);
  const int px = static_cast<int>(std::floor(p.x())), py = static_cast<int>(std::floor(p.y()));
  const auto text = pixel_readout(ctx, camera, px, py);
  if (!text) return;
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 size = ImGui::CalcTextSize(text->c_str());
  const ImVec2 at(f.origin.x + 8, f.origin.y + f.h - size.y - 14);
  draw->AddRectFilled(ImVec2(at.x - 4, at.y - 4), ImVec2(at.x + size.x + 4, at.y + size.y + 4),
                      IM_COL32(0, 0, 0, 170), 3.f);
  draw->AddText(at, IM_COL32(240, 240, 240, 255), text->c_str());
  if (f.zoom >= 8.f) {
    // Outline the pixel under the cursor once pixels are big enough to see.
    const ImVec2 a(f.top_left().x + px * f.zoom, f.top_left().y + py * f.zoom);
    draw->AddRect(a, ImVec2(a.x + f.zoom, a.y + f.zoom), IM_COL32(255, 255, 255, 200));
  }
}

}  // namespace

void draw_camera_image(CapturePanelContext& ctx, const Rect& rect) {
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  begin_fixed_window("Viewport", rect,
                     ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar |
                         ImGuiWindowFlags_NoScrollWithMouse);
  ImGui::PopStyleVar();
  CaptureViewState& st = ctx.capture;
  ImageFrame f;
  f.origin = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  f.w = std::max(1.f, avail.x), f.h = std::max(1.f, avail.y);
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddRectFilled(f.origin, ImVec2(f.origin.x + f.w, f.origin.y + f.h),
                      IM_COL32(24, 25, 28, 255));
  ImGui::InvisibleButton("##image", ImVec2(f.w, f.h),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                             ImGuiButtonFlags_MouseButtonMiddle);
  const bool hovered = ImGui::IsItemHovered();
  const Camera* camera = capture_camera(ctx.scene, st.camera, nullptr);
  if (!camera) {
    draw->AddText(ImVec2(f.origin.x + 12, f.origin.y + 10), IM_COL32(200, 200, 200, 255),
                  "No camera to show: open a capture folder (File > Open capture...).");
    ImGui::End();
    return;
  }
  const float iw = static_cast<float>(camera->width), ih = static_cast<float>(camera->height);
  const float fit = std::min(f.w / iw, f.h / ih);
  f.zoom = st.zoom > 0.f ? st.zoom : fit;
  f.centre = st.centre.x() >= 0.f ? st.centre : Eigen::Vector2f(iw * 0.5f, ih * 0.5f);
  pan_and_zoom(st, f, fit, hovered);
  draw_picture(ctx, *camera, f);
  draw_captions(st, *camera, f);
  if (hovered) draw_pixel_readout(ctx, *camera, f);
  ImGui::End();
}

}  // namespace ss
