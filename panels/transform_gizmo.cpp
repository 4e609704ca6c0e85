// The viewport's transform gizmo for the selected node: axis arrows (move along an axis, the
// centre in the view plane), rings (rotate about an axis) or a centre box (uniform scale), with
// snapping; every drag is one undo step. Numeric entry stays in the inspector.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "panels/panels.hpp"

namespace ss {

namespace {

constexpr float kHandlePixels = 80.f;  // arrow length and ring radius on screen
constexpr float kPickPixels = 7.f;     // how near the mouse must be to a handle
constexpr int kRingSegments = 48;
constexpr float kSnapMetres = 0.01f, kSnapDegrees = 15.f, kSnapScale = 0.1f;
const ImU32 kAxisColors[3] = {IM_COL32(230, 70, 70, 255), IM_COL32(90, 200, 90, 255),
                              IM_COL32(80, 130, 240, 255)};

// The gizmo's screen geometry this frame: the pivot and, per axis, the screen direction and
// the pixels one metre along it spans there.
struct GizmoFrame {
  Eigen::Vector2f pivot;
  std::array<Eigen::Vector2f, 3> direction;
  std::array<float, 3> pixels_per_metre{};
  float metres = 0;  // world length of kHandlePixels at the pivot
  std::array<std::vector<Eigen::Vector2f>, 3> rings;
  bool visible = false;
};

Eigen::Vector2f screen(const ViewCamera& camera, const Eigen::Vector3f& p, ImVec2 origin) {
  const Eigen::Vector3f s = camera.project(p);
  return {s.x() + origin.x, s.y() + origin.y};
}

GizmoFrame gizmo_frame(const ViewCamera& camera, const Eigen::Vector3f& pivot, ImVec2 origin) {
  GizmoFrame f;
  const Eigen::Vector3f in_eye = (camera.view * pivot.homogeneous()).head<3>();
  if (!(in_eye.z() < -camera.near_plane)) return f;  // behind the camera
  f.pivot = screen(camera, pivot, origin);
  const float probe = 0.01f * (camera.eye - pivot).norm();
  float longest = 0;
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector2f d =
        screen(camera, pivot + probe * Eigen::Vector3f::Unit(a), origin) - f.pivot;
    f.pixels_per_metre[a] = d.norm() / probe;
    f.direction[a] = d.norm() > 1e-6f ? Eigen::Vector2f(d.normalized()) : Eigen::Vector2f::Zero();
    longest = std::max(longest, f.pixels_per_metre[a]);
  }
  if (!(longest > 0)) return f;
  f.metres = kHandlePixels / longest;
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3f u = Eigen::Vector3f::Unit((a + 1) % 3),
                          v = Eigen::Vector3f::Unit((a + 2) % 3);
    for (int i = 0; i <= kRingSegments; ++i) {
      const float t = 2 * std::numbers::pi_v<float> * i / kRingSegments;
      f.rings[a].push_back(
          screen(camera, pivot + f.metres * (std::cos(t) * u + std::sin(t) * v), origin));
    }
  }
  f.visible = true;
  return f;
}

float segment_distance(const Eigen::Vector2f& p, const Eigen::Vector2f& a,
                       const Eigen::Vector2f& b) {
  const Eigen::Vector2f ab = b - a;
  const float t =
      ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.f, 1.f) : 0.f;
  return (a + t * ab - p).norm();
}

// The handle under screen point p, or -1.
int hot_handle(const GizmoFrame& f, GizmoMode mode, const Eigen::Vector2f& p) {
  if ((p - f.pivot).norm() < 2 * kPickPixels && mode != GizmoMode::Rotate) return 3;
  int best = -1;
  float nearest = kPickPixels;
  for (int a = 0; a < 3; ++a) {
    float d = std::numeric_limits<float>::infinity();
    if (mode == GizmoMode::Rotate) {
      for (int i = 0; i < kRingSegments; ++i)
        d = std::min(d, segment_distance(p, f.rings[a][i], f.rings[a][i + 1]));
    } else if (mode == GizmoMode::Move) {
      d = segment_distance(p, f.pivot, f.pivot + kHandlePixels * f.direction[a]);
    }
    if (d < nearest) nearest = d, best = a;
  }
  return best;
}

float snapped(float value, float step, bool snap) {
  return snap ? std::round(value / step) * step : value;
}

// The parent's rotation (world from parent), to turn world motions into the local transform.
Eigen::Matrix3f parent_rotation(const Scene& scene, NodeId id) {
  const Node* n = scene.find(id);
  if (!n || !n->parent) return Eigen::Matrix3f::Identity();
  const Eigen::Matrix3f m = scene.world_matrix(n->parent).topLeftCorner<3, 3>();
  return Eigen::Quaternionf(m).normalized().toRotationMatrix();
}

// The turn about `axis` (radians, right-handed) from the mouse at `start` to `mouse`: measured
// in the ring's plane where the mouse rays meet it, or, with the plane seen edge-on, as the
// angle the mouse sweeps around the pivot on screen.
float ring_angle(const ViewCamera& camera, const GizmoState& g, const Eigen::Vector3f& axis,
                 const GizmoFrame& f, const Eigen::Vector2f& start, const Eigen::Vector2f& mouse,
                 ImVec2 origin) {
  const Ray a = camera.pick_ray(start.x() - origin.x, start.y() - origin.y);
  const Ray b = camera.pick_ray(mouse.x() - origin.x, mouse.y() - origin.y);
  const float da = axis.dot(a.direction), db = axis.dot(b.direction);
  if (std::abs(da) > 0.15f && std::abs(db) > 0.15f) {
    const Eigen::Vector3f u = a.origin + axis.dot(g.pivot - a.origin) / da * a.direction - g.pivot;
    const Eigen::Vector3f v = b.origin + axis.dot(g.pivot - b.origin) / db * b.direction - g.pivot;
    return std::atan2(axis.dot(u.cross(v)), u.dot(v));
  }
  const Eigen::Vector2f p = start - f.pivot, q = mouse - f.pivot;
  const float angle = std::atan2(p.x() * q.y() - p.y() * q.x(), p.dot(q));  // screen, y down
  // Seen from the side the axis points to, a positive turn is anticlockwise on screen.
  return axis.dot(camera.eye - g.pivot) > 0 ? -angle : angle;
}

// The node's transform for the drag so far (mouse at `mouse`, viewport pixels).
Transform dragged(const Scene& scene, const GizmoState& g, const ViewCamera& camera,
                  const GizmoFrame& f, const Eigen::Vector2f& mouse, ImVec2 origin, bool snap) {
  Transform t = g.start;
  const Eigen::Vector2f start(g.start_x, g.start_y);
  const Eigen::Matrix3f to_parent = parent_rotation(scene, g.node).transpose();
  if (g.mode == GizmoMode::Move) {
    Eigen::Vector3f world = Eigen::Vector3f::Zero();
    if (g.hot < 3) {
      const float along = (mouse - start).dot(f.direction[g.hot]) / f.pixels_per_metre[g.hot];
      world[g.hot] = snapped(along, kSnapMetres, snap);
    } else {
      // The view plane through the pivot, where the mouse rays of start and now meet it.
      const Eigen::Vector3f normal = (g.pivot - camera.eye).normalized();
      const auto on_plane = [&](const Eigen::Vector2f& m) {
        const Ray r = camera.pick_ray(m.x() - origin.x, m.y() - origin.y);
        const float d = normal.dot(r.direction);
        return Eigen::Vector3f(std::abs(d) > 1e-6f
                                   ? r.origin + normal.dot(g.pivot - r.origin) / d * r.direction
                                   : g.pivot);
      };
      world = on_plane(mouse) - on_plane(start);
      for (int a = 0; a < 3; ++a) world[a] = snapped(world[a], kSnapMetres, snap);
    }
    t.translation += to_parent * world;
  } else if (g.mode == GizmoMode::Rotate) {
    const Eigen::Vector3f axis = Eigen::Vector3f::Unit(g.hot);
    const float degrees = snapped(
        ring_angle(camera, g, axis, f, start, mouse, origin) * 180 / std::numbers::pi_v<float>,
        kSnapDegrees, snap);
    const Eigen::Vector3f local_axis = to_parent * axis;
    t.rotation = (Eigen::Quaternionf(
                      Eigen::AngleAxisf(degrees * std::numbers::pi_v<float> / 180, local_axis)) *
                  g.start.rotation)
                     .normalized();
  } else {
    const float from = std::max((start - f.pivot).norm(), 1.f);
    const float factor =
        std::max(snapped((mouse - f.pivot).norm() / from, kSnapScale, snap), 0.01f);
    t.scale = g.start.scale * factor;
  }
  return t;
}

const char* drag_label(GizmoMode mode) {
  return mode == GizmoMode::Move ? "Move" : mode == GizmoMode::Rotate ? "Rotate" : "Scale";
}

// The node the gizmo works on: the single selected node, unless it is the camera rig.
NodeId gizmo_node(const Scene& scene) {
  const std::vector<NodeId> selected = scene.selection();
  if (selected.size() != 1) return 0;
  const Node* n = scene.find(selected.front());
  return n && n->kind != NodeKind::CameraRig ? n->id : 0;
}

}  // namespace

bool update_transform_gizmo(StudioContext& ctx, const ViewCamera& camera, ImVec2 origin) {
  GizmoState& g = ctx.viewport.gizmo;
  const ImGuiIO& io = ImGui::GetIO();
  const Eigen::Vector2f mouse(io.MousePos.x, io.MousePos.y);
  if (g.dragging) {
    if (!ctx.scene.contains(g.node)) {
      g.dragging = false;
      if (ctx.undo.in_step()) ctx.undo.cancel();
      return false;
    }
    const GizmoFrame f = gizmo_frame(camera, g.pivot, origin);
    const bool snap = g.snap || io.KeyCtrl;
    if (f.visible)
      ctx.scene.set_transform(g.node, dragged(ctx.scene, g, camera, f, mouse, origin, snap));
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      g.dragging = false;
      ctx.undo.commit();
    }
    return true;
  }
  g.node = gizmo_node(ctx.scene);
  g.hot = -1;
  if (!g.node || !ctx.viewport.hovered || ctx.undo.in_step()) return false;
  g.pivot = ctx.scene.world_matrix(g.node).topRightCorner<3, 1>();
  const GizmoFrame f = gizmo_frame(camera, g.pivot, origin);
  if (!f.visible) return false;
  g.hot = hot_handle(f, g.mode, mouse);
  if (g.hot < 0) return false;
  if (ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    g.dragging = true;
    g.start = ctx.scene.find(g.node)->local;
    g.start_x = mouse.x();
    g.start_y = mouse.y();
    ctx.undo.begin(std::string(drag_label(g.mode)) + " " + ctx.scene.find(g.node)->name);
  }
  return true;
}

void draw_transform_gizmo(StudioContext& ctx, const ViewCamera& camera, ImVec2 origin) {
  const GizmoState& g = ctx.viewport.gizmo;
  const NodeId node = g.dragging ? g.node : gizmo_node(ctx.scene);
  if (!node || !ctx.scene.contains(node)) return;
  const Eigen::Vector3f pivot = ctx.scene.world_matrix(node).topRightCorner<3, 1>();
  const GizmoFrame f = gizmo_frame(camera, pivot, origin);
  if (!f.visible) return;
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const auto im = [](const Eigen::Vector2f& p) { return ImVec2(p.x(), p.y()); };
  const auto color = [&](int handle, ImU32 base) {
    return g.hot == handle ? IM_COL32(255, 230, 90, 255) : base;
  };
  for (int a = 0; a < 3; ++a) {
    const ImU32 c = color(a, kAxisColors[a]);
    if (g.mode == GizmoMode::Rotate) {
      std::vector<ImVec2> ring;
      for (const Eigen::Vector2f& p : f.rings[a]) ring.push_back(im(p));
      draw->AddPolyline(ring.data(), static_cast<int>(ring.size()), c, 0, g.hot == a ? 3.f : 2.f);
    } else {
      const Eigen::Vector2f end = f.pivot + kHandlePixels * f.direction[a];
      draw->AddLine(im(f.pivot), im(end), g.mode == GizmoMode::Scale ? kAxisColors[a] : c, 2.f);
      if (g.mode == GizmoMode::Move) draw->AddCircleFilled(im(end), 4.f, c);
    }
  }
  if (g.mode != GizmoMode::Rotate) {
    const float r = g.mode == GizmoMode::Scale ? 7.f : 5.f;
    draw->AddRect(ImVec2(f.pivot.x() - r, f.pivot.y() - r),
                  ImVec2(f.pivot.x() + r, f.pivot.y() + r), color(3, IM_COL32(230, 230, 230, 255)),
                  0, 0, 2.f);
  }
}

void draw_gizmo_options(GizmoState& gizmo) {
  int mode = static_cast<int>(gizmo.mode);
  ImGui::RadioButton("Move", &mode, 0);
  ImGui::SameLine();
  ImGui::RadioButton("Rotate", &mode, 1);
  ImGui::SameLine();
  ImGui::RadioButton("Scale", &mode, 2);
  if (!gizmo.dragging) gizmo.mode = static_cast<GizmoMode>(mode);
  ImGui::SameLine();
  ImGui::Checkbox("Snap", &gizmo.snap);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("gizmo drags in steps of 1 cm, 15 degrees, 0.1 of scale (or hold Ctrl)");
}

}  // namespace ss
