#include "app/workspaces/groom_workspace.hpp"

#include "core/groom/fibre_job.hpp"

#include <chrono>
#include <cmath>
#include <cstring>

namespace ss {

namespace {

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  return (h ^ (v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2))) * 0x100000001b3ull;
}

template <class T>
std::uint64_t bits(const T& v) {
  std::uint64_t out = 0;
  std::memcpy(&out, &v, std::min(sizeof(T), sizeof(out)));
  return out;
}

NodeId find_fibres(const Scene& scene, NodeId remembered) {
  if (remembered && scene.contains(remembered) &&
      scene.find(remembered)->kind == NodeKind::StrandSet)
    return remembered;
  for (NodeId id : scene.nodes_of_kind(NodeKind::StrandSet))
    if (scene.find(id)->name == "Fibres") return id;
  return 0;
}

}  // namespace

ViewSettings GroomWorkspace::view_defaults() {
  ViewSettings s;
  s.show_cameras = false;
  s.show_guides = true;
  s.strand_style = StrandStyle::Ribbons;
  return s;
}

GroomWorkspace::GroomWorkspace(WorkspaceHost& host) : host_(host) {
  make_shortcuts();
}

void GroomWorkspace::make_shortcuts() {
  const auto tool = [this](GroomTool t) { return [this, t] { state_.tool = t; }; };
  const auto op = [this](GuideOp o) {
    return [this, o] {
      GroomPanelContext ctx = panel_context();
      apply_guide_op(ctx, o);
    };
  };
  const auto row = [](const char* id, Key key, bool shift, const char* action,
                      std::function<void()> run) {
    return Shortcut{id, key, false, shift, ShortcutScope::Window, action, std::move(run), {}};
  };
  shortcuts_ = {
      row("groom.select", Key::Q, false, "Select tool", tool(GroomTool::Select)),
      row("groom.draw", Key::D, false, "Draw a guide on the surface", tool(GroomTool::Draw)),
      row("groom.move", Key::G, false, "Move guide points", tool(GroomTool::Move)),
      row("groom.scalp", Key::B, false, "Paint the scalp", tool(GroomTool::PaintScalp)),
      row("groom.delete", Key::X, false, "Delete the selected guide", op(GuideOp::Delete)),
      row("groom.mirror", Key::M, false, "Mirror the selected guide", op(GuideOp::Mirror)),
      row("groom.mirror-all", Key::M, true, "Mirror every guide", op(GuideOp::MirrorAll)),
      row("groom.resample", Key::R, false, "Resample the selected guide", op(GuideOp::Resample)),
      row("groom.smooth", Key::W, false, "Smooth the selected guide", op(GuideOp::Smooth)),
  };
}

void GroomWorkspace::on_scene_replaced() {
  state_.guide = state_.point = -1;
  state_.regenerating = state_.building_volume = false;
  state_.fibres_node = 0;
  state_.fibres_key = 0;
  state_.volume.reset();
  state_.surfaces.reset();
  state_.scalp.reset();
  state_.stroke.clear();
  state_.stroke_screen.clear();
  state_.dragging = false;
  fibre_generator_.reset();
}

std::vector<NodeId> GroomWorkspace::referenced_nodes() const {
  if (!state_.fibres_node) return {};
  return {state_.fibres_node};
}

void GroomWorkspace::on_job_finished(const JobOutcome& outcome) {
  if (outcome.id == fibre_job_) state_.regenerating = false;
  if (outcome.id == volume_job_) state_.building_volume = false;
}

void GroomWorkspace::tick(double, bool) {
  update_fibres();
}

void GroomWorkspace::adjust_view_settings(ViewSettings& settings) const {
  settings.highlight_guide = state_.guide;
  settings.highlight_point = state_.point;
}

GroomPanelContext GroomWorkspace::panel_context() {
  return {host_.scene(), host_.undo(), host_.viewport(), host_.file_dialog(),
          state_,        *this,        shortcuts_};
}

void GroomWorkspace::draw_panel(const Rect& rect) {
  GroomPanelContext ctx = panel_context();
  draw_groom_view(ctx, rect);
}

void GroomWorkspace::handle_viewport_tool(const ViewportFrame& frame) {
  GroomPanelContext ctx = panel_context();
  handle_groom_tool(ctx, frame.camera, frame.origin, frame.hovered);
}

void GroomWorkspace::draw_viewport_overlay(const ViewportFrame& frame) {
  GroomPanelContext ctx = panel_context();
  draw_groom_overlay(ctx, frame.camera, frame.origin, frame.hovered);
}

nlohmann::json GroomWorkspace::save_state() const {
  const GroomViewState& g = state_;
  return {{"version", 1},
          {"fibre_count", g.fibre_count},
          {"live", g.fibres_live},
          {"root_seed", g.root_seed},
          {"weighting", groom::fibre_weighting_name(g.binding.weighting)},
          {"neighbours", g.binding.neighbours},
          {"clump", g.fibres.clump},
          {"clump_profile", g.fibres.clump_profile},
          {"frizz", g.fibres.frizz},
          {"frizz_wavelength", g.fibres.frizz_wavelength},
          {"length_variation", g.fibres.length_variation},
          {"seed", g.fibres.seed}};
}

void GroomWorkspace::load_state(const nlohmann::json& j) {
  // Options are validated one by one so a project from a newer version keeps what it can;
  // projects before workspace versions stored the same keys without one.
  if (!j.is_object()) throw std::runtime_error("not an object");
  if (j.contains("version") && j["version"] != 1) throw std::runtime_error("unknown version");
  GroomViewState g = state_;
  auto number = [&](const char* key, auto& out, double lo, double hi) {
    if (!j.contains(key) || !j[key].is_number()) return;
    const double v = j[key].get<double>();
    if (std::isfinite(v) && v >= lo && v <= hi)
      out = static_cast<std::remove_reference_t<decltype(out)>>(v);
  };
  number("fibre_count", g.fibre_count, 1, 4'000'000);
  number("root_seed", g.root_seed, 0, 1e18);
  number("neighbours", g.binding.neighbours, 1, 4);
  number("clump", g.fibres.clump, 0, 1);
  number("clump_profile", g.fibres.clump_profile, 1e-3, 100);
  number("frizz", g.fibres.frizz, 0, 1);
  number("frizz_wavelength", g.fibres.frizz_wavelength, 1e-4, 10);
  number("length_variation", g.fibres.length_variation, 0, 0.99);
  number("seed", g.fibres.seed, 0, 1e18);
  if (j.contains("live") && j["live"].is_boolean()) g.fibres_live = j["live"].get<bool>();
  if (j.contains("weighting") && j["weighting"].is_string())
    groom::parse_fibre_weighting(j["weighting"].get<std::string>(), &g.binding.weighting);
  state_ = std::move(g);
}

void GroomWorkspace::reset_state() {
  const GroomViewState defaults;
  state_.fibre_count = defaults.fibre_count;
  state_.fibres_live = defaults.fibres_live;
  state_.root_seed = defaults.root_seed;
  state_.binding = defaults.binding;
  state_.fibres = defaults.fibres;
}

void GroomWorkspace::generate_fibres() {
  const Node* guides = host_.scene().first_of_kind(NodeKind::GuideSet);
  if (!guides || !scalp_mesh_node(host_.scene())) {
    post(Message::Warning, "fibres need a guide set and a mesh with a scalp");
    return;
  }
  state_.fibres_node = find_fibres(host_.scene(), state_.fibres_node);
  host_.undo().begin("Generate fibres");
  for (NodeId id : host_.scene().nodes_of_kind(NodeKind::StrandSet))
    if (id != state_.fibres_node && host_.scene().find(id)->visible)
      host_.scene().set_visible(id, false);
  if (!state_.fibres_node)
    state_.fibres_node = host_.scene().add(
        "Fibres", std::make_shared<const StrandSetData>(StrandSetData::uniform(0, 2)));
  host_.scene().set_visible(state_.fibres_node, true);
  host_.undo().commit();
  state_.fibres_live = true;
  state_.fibres_key = 0;
}

void GroomWorkspace::update_fibres() {
  if (!state_.fibres_live || state_.regenerating) return;
  state_.fibres_node = find_fibres(host_.scene(), state_.fibres_node);
  if (!state_.fibres_node) return;
  const Node* guides_node = host_.scene().first_of_kind(NodeKind::GuideSet);
  const NodeId mesh_id = scalp_mesh_node(host_.scene());
  if (!guides_node || !mesh_id) return;
  auto guides = guides_node->as<GuideSetData>();
  auto mesh = host_.scene().find(mesh_id)->as<MeshData>();
  if (!guides || !mesh || guides->curves.strand_count() == 0) return;
  groom::GroomDescription d;
  d.fibre_count = static_cast<std::size_t>(std::max(1, state_.fibre_count));
  d.root_seed = state_.root_seed;
  d.binding = state_.binding;
  d.fibres = state_.fibres;
  d.fibres.points = 100;
  std::uint64_t key = 0xcbf29ce484222325ull;
  for (std::uint64_t v :
       {bits(guides.get()), bits(mesh.get()), bits(state_.volume.get()), bits(d.fibre_count),
        bits(d.root_seed), bits(d.binding.weighting), bits(d.binding.neighbours),
        bits(d.fibres.clump), bits(d.fibres.clump_profile), bits(d.fibres.frizz),
        bits(d.fibres.frizz_wavelength), bits(d.fibres.length_variation), bits(d.fibres.seed)})
    key = mix(key, v);
  if (key == state_.fibres_key) return;
  state_.fibres_key = key;
  state_.regenerating = true;
  if (!fibre_generator_) fibre_generator_ = std::make_shared<groom::FibreGenerator>();
  auto generator = fibre_generator_;
  auto volume = state_.volume;
  const NodeId target = state_.fibres_node;
  fibre_job_ = host_.jobs().submit(
      "Fibres",
      [this, generator, mesh, guides, d, volume, target](JobProgress& progress) -> JobCompletion {
        const auto start = std::chrono::steady_clock::now();
        // The same job as `strand-studio groom`; inside the hair surface once one is built.
        groom::FibreJobOptions options;
        options.description = d;
        options.contain = volume != nullptr;
        options.volume = volume;
        const groom::FibreSource source{"the scene", mesh, guides, nullptr, {}};
        auto fibres = std::make_shared<const StrandSetData>(
            groom::run_fibre_job(source, options, &progress, generator.get()).fibres);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count();
        return [this, fibres, target, ms] {
          state_.regenerating = false;
          state_.last_fibre_ms = ms;
          if (!host_.scene().contains(target)) return;
          host_.undo().untracked([&] { host_.scene().set_payload(target, fibres); });
        };
      });
}

void GroomWorkspace::build_hair_surface() {
  if (state_.building_volume) return;
  const NodeId mesh_id = scalp_mesh_node(host_.scene());
  std::shared_ptr<const StrandSetData> strands;
  for (NodeId id : host_.scene().nodes_of_kind(NodeKind::StrandSet)) {
    const Node& n = *host_.scene().find(id);
    if (n.visible && id != state_.fibres_node)
      if (auto s = n.as<StrandSetData>(); s && s->strand_count() > 0) {
        strands = s;
        break;
      }
  }
  if (!mesh_id || !strands) {
    post(Message::Warning, "the hair surface needs a head mesh with a scalp and visible strands");
    return;
  }
  auto head = host_.scene().find(mesh_id)->as<MeshData>();
  state_.building_volume = true;
  volume_job_ = host_.jobs().submit(
      "Hair surface", [this, head, strands](JobProgress& progress) -> JobCompletion {
        progress.set_status("voxelising strands");
        auto volume =
            std::make_shared<const geom::HairVolume>(geom::build_hair_volume(*head, *strands));
        return [this, volume] {
          state_.building_volume = false;
          state_.volume = volume;
          host_.undo().begin("Build hair surface");
          for (NodeId id : host_.scene().nodes_of_kind(NodeKind::Mesh))
            if (host_.scene().find(id)->name == "Hair surface") host_.scene().remove(id);
          host_.scene().add("Hair surface", volume->surface);
          host_.undo().commit();
          post(Message::Info, "Built the hair surface: " +
                                  std::to_string(volume->surface->mesh.n_faces()) + " triangles");
        };
      });
}

}  // namespace ss
