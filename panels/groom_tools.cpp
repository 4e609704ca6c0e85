// The Groom workspace's viewport tools: draw a guide with a stroke on the hair mesh, drag
// control points along the surface, paint the scalp. Every edit is one undo step.
#include <cmath>

#include "core/groom/guide_edit.hpp"
#include "panels/groom_panel.hpp"
#include "panels/panels.hpp"

namespace ss {

const char* groom_tool_name(GroomTool tool) {
  switch (tool) {
    case GroomTool::Select:
      return "Select";
    case GroomTool::Draw:
      return "Draw";
    case GroomTool::Move:
      return "Move";
    case GroomTool::PaintScalp:
      return "Paint scalp";
  }
  return "Select";
}

NodeId scalp_mesh_node(const Scene& scene) {
  if (const Node* g = scene.first_of_kind(NodeKind::GuideSet))
    if (auto guides = g->as<GuideSetData>())
      if (const Node* m = scene.find(guides->mesh))
        if (auto mesh = m->as<MeshData>(); mesh && mesh->count_label(RegionLabel::Scalp) > 0)
          return m->id;
  for (NodeId id : scene.nodes_of_kind(NodeKind::Mesh))
    if (auto mesh = scene.find(id)->as<MeshData>();
        mesh && mesh->count_label(RegionLabel::Scalp) > 0)
      return id;
  return 0;
}

void sync_groom_surfaces(GroomPanelContext& ctx) {
  GroomViewState& st = ctx.groom;
  if (!st.surfaces) st.surfaces = std::make_shared<geom::SurfaceQuery>();
  try {
    st.surfaces->sync(ctx.scene);
  } catch (const std::exception& e) {
    ctx.commands.post(Message::Error, std::string("surface queries: ") + e.what());
    st.surfaces = std::make_shared<geom::SurfaceQuery>();
  }
  std::shared_ptr<const MeshData> mesh;
  if (const NodeId id = scalp_mesh_node(ctx.scene)) mesh = ctx.scene.find(id)->as<MeshData>();
  if (!mesh)
    st.scalp.reset();
  else if (!st.scalp || st.scalp->mesh() != mesh)
    st.scalp = std::make_shared<groom::RegionSurface>(mesh);
}

namespace {

// The first guide set, created (bound to the scalp mesh) when there is none and `create`.
NodeId guide_set_node(GroomPanelContext& ctx, bool create) {
  if (const Node* g = ctx.scene.first_of_kind(NodeKind::GuideSet)) return g->id;
  if (!create) return 0;
  GuideSetData empty;
  empty.mesh = scalp_mesh_node(ctx.scene);
  empty.curves = StrandSetData::from_polylines({});
  return ctx.scene.add("Guides", std::make_shared<const GuideSetData>(std::move(empty)));
}

geom::SurfaceHit pick_surface(const GroomPanelContext& ctx, const ViewCamera& camera,
                              ImVec2 local) {
  const Ray ray = camera.pick_ray(local.x, local.y);
  return ctx.groom.surfaces ? ctx.groom.surfaces->pick(ray.origin, ray.direction)
                            : geom::SurfaceHit{};
}

void add_drawn_guide(GroomPanelContext& ctx) {
  GroomViewState& st = ctx.groom;
  if (st.stroke.size() < 2 || !st.scalp || st.scalp->empty()) {
    if (!st.scalp || st.scalp->empty())
      ctx.commands.post(Message::Warning,
                        "no scalp to root the guide on: paint one with the scalp brush");
    return;
  }
  const auto root = st.scalp->snap(st.stroke.front().point);
  if (!root) return;
  groom::Polyline curve = groom::guide_from_stroke(st.stroke, st.offset, *root, st.points);
  if (curve.empty()) return;
  groom::keep_above_surface(curve, *st.surfaces, st.offset * 0.5f);
  ctx.undo.begin(st.symmetric ? "Draw guide (mirrored)" : "Draw guide");
  const NodeId id = guide_set_node(ctx, true);
  auto guides = ctx.scene.find(id)->as<GuideSetData>();
  const std::size_t index = guides->curves.strand_count();
  GuideSetData next = groom::with_guide_added(*guides, curve, *root, groom::guide_color(index));
  if (st.symmetric) next = groom::with_guides_mirrored(next, {index}, *st.scalp);
  ctx.scene.set_payload(id, std::make_shared<const GuideSetData>(std::move(next)));
  ctx.undo.commit();
  st.guide = static_cast<int>(index);
  st.point = -1;
}

// The guide point nearest to the cursor on screen, within `pixels`.
bool nearest_point(const GuideSetData& guides, const ViewCamera& camera, ImVec2 local, float pixels,
                   int* guide, int* point) {
  float best = pixels * pixels;
  bool found = false;
  const StrandSetData& c = guides.curves;
  for (std::size_t s = 0; s < c.strand_count(); ++s)
    for (std::uint32_t i = c.offsets[s]; i < c.offsets[s + 1]; ++i) {
      const Eigen::Vector3f p = camera.project(c.positions.row(i).transpose());
      if (!(p.z() > -1.f && p.z() < 1.f)) continue;
      const float d = (p.x() - local.x) * (p.x() - local.x) + (p.y() - local.y) * (p.y() - local.y);
      if (d < best) {
        best = d;
        *guide = static_cast<int>(s);
        *point = static_cast<int>(i - c.offsets[s]);
        found = true;
      }
    }
  return found;
}

void paint_scalp(GroomPanelContext& ctx, const geom::SurfaceHit& hit) {
  const GroomViewState& st = ctx.groom;
  if (!hit.valid()) return;
  const Node* node = ctx.scene.find(static_cast<NodeId>(hit.tag));
  auto mesh = node ? node->as<MeshData>() : nullptr;
  if (!mesh) return;
  auto painted = std::make_shared<MeshData>(*mesh);
  if (!painted->has_labels())
    painted->labels.assign(painted->mesh.n_vertices(),
                           static_cast<std::uint8_t>(RegionLabel::Unlabelled));
  const Eigen::Matrix4f to_mesh = ctx.scene.world_matrix(node->id).inverse();
  const Eigen::Vector3f centre = (to_mesh * hit.point.homogeneous()).head<3>();
  const auto value =
      static_cast<std::uint8_t>(st.brush_erase ? RegionLabel::Unlabelled : RegionLabel::Scalp);
  bool changed = false;
  for (auto v : painted->mesh.vertices()) {
    const auto p = painted->mesh.point(v);
    if ((Eigen::Vector3f(p[0], p[1], p[2]) - centre).squaredNorm() >
        st.brush_radius * st.brush_radius)
      continue;
    auto& label = painted->labels[static_cast<std::size_t>(v.idx())];
    if (label != value) label = value, changed = true;
  }
  if (changed) ctx.scene.set_payload(node->id, std::shared_ptr<const MeshData>(painted));
}

}  // namespace

bool handle_groom_tool(GroomPanelContext& ctx, const ViewCamera& camera, ImVec2 origin,
                       bool hovered) {
  GroomViewState& st = ctx.groom;
  if (st.tool == GroomTool::Select) return false;
  ImGuiIO& io = ImGui::GetIO();
  if (io.KeyAlt) return false;  // Alt+drag orbits, as in DCC tools
  const ImVec2 local(io.MousePos.x - origin.x, io.MousePos.y - origin.y);
  const bool pressed = hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left);
  const bool held = ImGui::IsMouseDown(ImGuiMouseButton_Left);
  const bool released = ImGui::IsMouseReleased(ImGuiMouseButton_Left);
  if (!pressed && !st.dragging) return false;
  sync_groom_surfaces(ctx);

  switch (st.tool) {
    case GroomTool::Draw: {
      if (pressed) {
        st.stroke.clear();
        st.stroke_screen.clear();
        st.dragging = true;
      }
      if (held && st.dragging) {
        const Eigen::Vector2f screen(local.x, local.y);
        if (st.stroke_screen.empty() || (screen - st.stroke_screen.back()).norm() >= 2.f) {
          const geom::SurfaceHit hit = pick_surface(ctx, camera, local);
          if (hit.valid()) {
            st.stroke.push_back(hit);
            st.stroke_screen.push_back(screen);
          }
        }
      }
      if (released && st.dragging) {
        st.dragging = false;
        add_drawn_guide(ctx);
        st.stroke.clear();
        st.stroke_screen.clear();
      }
      break;
    }
    case GroomTool::Move: {
      const NodeId id = guide_set_node(ctx, false);
      auto guides = id ? ctx.scene.find(id)->as<GuideSetData>() : nullptr;
      if (!guides) return true;
      if (pressed) {
        int g = -1, p = -1;
        if (nearest_point(*guides, camera, local, 12.f, &g, &p)) {
          st.guide = g;
          st.point = p;
          st.drag_start = groom::guide_curve(*guides, static_cast<std::size_t>(g));
          st.dragging = true;
          ctx.undo.begin("Move guide point");
        } else {
          st.guide = st.point = -1;
        }
      }
      if (st.dragging && held && st.guide >= 0 && st.point >= 0 &&
          (io.MouseDelta.x != 0.f || io.MouseDelta.y != 0.f)) {
        const Eigen::Vector3f original = st.drag_start[static_cast<std::size_t>(st.point)];
        Eigen::Vector3f target;
        const geom::SurfaceHit hit = pick_surface(ctx, camera, local);
        if (hit.valid()) {
          target = hit.point + st.offset * hit.normal;
        } else {
          // Off the surface: stay at the point's depth, on the plane facing the camera.
          const Ray ray = camera.pick_ray(local.x, local.y);
          const Eigen::Vector3f n = (original - camera.eye).normalized();
          const float t = (original - ray.origin).dot(n) / std::max(1e-6f, ray.direction.dot(n));
          target = ray.origin + t * ray.direction;
        }
        groom::Polyline moved = groom::drag_point(st.drag_start, st.point, target, st.drag_radius);
        groom::keep_above_surface(moved, *st.surfaces, st.offset * 0.5f);
        std::optional<groom::GuideRoot> root;
        if (st.point == 0 && st.scalp) {
          // Moving a root slides it over the scalp.
          root = st.scalp->snap(moved[0]);
          if (root) moved[0] = root->position;
        }
        ctx.scene.set_payload(id, std::make_shared<const GuideSetData>(groom::with_guide_replaced(
                                      *guides, static_cast<std::size_t>(st.guide), moved, root)));
      }
      if (released && st.dragging) {
        st.dragging = false;
        if (ctx.undo.in_step()) ctx.undo.commit();
      }
      break;
    }
    case GroomTool::PaintScalp: {
      if (pressed) {
        st.dragging = true;
        ctx.undo.begin(st.brush_erase ? "Erase scalp" : "Paint scalp");
      }
      if (st.dragging && held) paint_scalp(ctx, pick_surface(ctx, camera, local));
      if (released && st.dragging) {
        st.dragging = false;
        if (ctx.undo.in_step()) ctx.undo.commit();
      }
      break;
    }
    case GroomTool::Select:
      break;
  }
  return true;
}

void draw_groom_overlay(GroomPanelContext& ctx, const ViewCamera& camera, ImVec2 origin,
                        bool hovered) {
  GroomViewState& st = ctx.groom;
  ImDrawList* draw = ImGui::GetWindowDrawList();
  if (st.tool == GroomTool::Draw && st.stroke_screen.size() >= 2)
    for (std::size_t i = 1; i < st.stroke_screen.size(); ++i)
      draw->AddLine(
          ImVec2(origin.x + st.stroke_screen[i - 1].x(), origin.y + st.stroke_screen[i - 1].y()),
          ImVec2(origin.x + st.stroke_screen[i].x(), origin.y + st.stroke_screen[i].y()),
          IM_COL32(120, 230, 255, 255), 2.f);
  if (st.tool == GroomTool::PaintScalp && hovered) {
    sync_groom_surfaces(ctx);
    const ImVec2 mouse = ImGui::GetIO().MousePos;
    const geom::SurfaceHit hit =
        pick_surface(ctx, camera, ImVec2(mouse.x - origin.x, mouse.y - origin.y));
    if (hit.valid()) {
      // The brush's radius on screen at the depth of the surface under the cursor.
      const Eigen::Vector3f right = camera.view.block<1, 3>(0, 0).transpose();
      const Eigen::Vector3f a = camera.project(hit.point),
                            b = camera.project(hit.point + right * st.brush_radius);
      const float r = std::max(2.f, (b - a).head<2>().norm());
      draw->AddCircle(mouse, r,
                      st.brush_erase ? IM_COL32(255, 120, 120, 255) : IM_COL32(120, 255, 160, 255),
                      48, 1.5f);
    }
  }
  char label[96];
  std::snprintf(label, sizeof(label), "Tool: %s%s", groom_tool_name(st.tool),
                st.tool == GroomTool::Select ? "" : "  (Alt+drag orbits)");
  draw->AddText(ImVec2(origin.x + 8, origin.y + 24), IM_COL32(230, 230, 230, 200), label);
}

}  // namespace ss
