#include "app/settings.hpp"

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/json_error.hpp"

namespace ss {

namespace {

nlohmann::json view_to_json(const ViewSettings& s) {
  return {{"strand_style", strand_style_name(s.strand_style)},
          {"strand_color", strand_color_mode_name(s.strand_color)},
          {"ribbon_width", s.ribbon_width},
          {"gaussian_radius_m", s.gaussian_radius_m},
          {"mip_filter", s.mip_filter},
          {"mip_filter_px2", s.mip_filter_px2},
          {"mesh_wireframe", s.mesh_wireframe},
          {"mesh_label_colors", s.mesh_label_colors},
          {"show_grid", s.show_grid},
          {"show_axes", s.show_axes},
          {"show_cameras", s.show_cameras},
          {"show_guides", s.show_guides}};
}

void view_from_json(const nlohmann::json& j, ViewSettings* s) {
  if (!j.is_object()) return;
  if (j.contains("strand_style"))
    parse_strand_style(j["strand_style"].get<std::string>(), &s->strand_style);
  if (j.contains("strand_color"))
    parse_strand_color_mode(j["strand_color"].get<std::string>(), &s->strand_color);
  s->ribbon_width = std::clamp(j.value("ribbon_width", s->ribbon_width), 1e-5f, 1e-2f);
  s->gaussian_radius_m =
      std::clamp(j.value("gaussian_radius_m", s->gaussian_radius_m), 1e-6f, 1e-2f);
  s->mip_filter = j.value("mip_filter", s->mip_filter);
  s->mip_filter_px2 = std::clamp(j.value("mip_filter_px2", s->mip_filter_px2), 0.f, 4.f);
  s->mesh_wireframe = j.value("mesh_wireframe", s->mesh_wireframe);
  s->mesh_label_colors = j.value("mesh_label_colors", s->mesh_label_colors);
  s->show_grid = j.value("show_grid", s->show_grid);
  s->show_axes = j.value("show_axes", s->show_axes);
  s->show_cameras = j.value("show_cameras", s->show_cameras);
  s->show_guides = j.value("show_guides", s->show_guides);
}

}  // namespace

std::filesystem::path default_config_dir() {
  if (const char* env = std::getenv("STRAND_STUDIO_CONFIG_DIR"); env && *env) return env;
  if (const char* xdg = std::getenv("XDG_CONFIG_HOME"); xdg && *xdg)
    return std::filesystem::path(xdg) / "strand-studio";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::filesystem::path(home) / ".config" / "strand-studio";
  return {};
}

StudioSettings load_settings(const std::filesystem::path& dir, std::string* warning) {
  StudioSettings s;
  if (dir.empty()) return s;
  const auto path = dir / "settings.json";
  std::ifstream in(path, std::ios::binary);
  if (!in) return s;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    const nlohmann::json j = parse_json_text(path, text);
    s.window_width = std::clamp(j.value("window_width", s.window_width), 320, 16384);
    s.window_height = std::clamp(j.value("window_height", s.window_height), 240, 16384);
    Workspace w;
    if (parse_workspace(j.value("workspace", std::string("groom")), &w)) s.workspace = w;
    if (j.contains("view") && j["view"].is_object())
      for (Workspace k : all_workspaces())
        if (j["view"].contains(workspace_id(k)))
          view_from_json(j["view"][workspace_id(k)], &s.view[static_cast<int>(k)]);
    s.last_directory = j.value("last_directory", std::string());
    s.autosave_idle_seconds = std::clamp(j.value("autosave_idle_seconds", 2.0), 0.5, 3600.0);
    s.autosave_interval_seconds =
        std::clamp(j.value("autosave_interval_seconds", 30.0), 1.0, 36000.0);
    s.ui_scale = std::clamp(j.value("ui_scale", 1.f), 0.5f, 3.f);
    if (j.contains("panels") && j["panels"].is_object()) {
      const auto& p = j["panels"];
      // 0 keeps the automatic width; dragged widths are kept within the screen by the layout.
      s.panels.left = std::clamp(p.value("left", 0.f), 0.f, 4000.f);
      s.panels.right = std::clamp(p.value("right", 0.f), 0.f, 4000.f);
      s.panels.outliner_share = std::clamp(p.value("outliner_share", 0.4f), 0.15f, 0.85f);
    }
  } catch (const FileError& e) {
    if (warning) *warning = std::string(e.what()) + "; settings ignored";
    return StudioSettings{};
  } catch (const std::exception&) {  // nlohmann's type errors, whose text names no setting
    if (warning)
      *warning = path.string() + ": a setting has a value of the wrong type; settings ignored";
    return StudioSettings{};
  }
  return s;
}

void save_settings(const std::filesystem::path& dir, const StudioSettings& s) {
  if (dir.empty()) return;
  std::filesystem::create_directories(dir);
  nlohmann::json j;
  j["window_width"] = s.window_width;
  j["window_height"] = s.window_height;
  j["workspace"] = workspace_id(s.workspace);
  for (Workspace k : all_workspaces())
    j["view"][workspace_id(k)] = view_to_json(s.view[static_cast<int>(k)]);
  j["last_directory"] = s.last_directory;
  j["autosave_idle_seconds"] = s.autosave_idle_seconds;
  j["autosave_interval_seconds"] = s.autosave_interval_seconds;
  j["ui_scale"] = s.ui_scale;
  j["panels"] = {{"left", s.panels.left},
                 {"right", s.panels.right},
                 {"outliner_share", s.panels.outliner_share}};
  write_file_atomic(dir / "settings.json", j.dump(2) + "\n");
}

}  // namespace ss
