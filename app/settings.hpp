#pragma once
// UI settings persisted between runs as JSON in $XDG_CONFIG_HOME/strand-studio/settings.json
// (or ~/.config/...). STRAND_STUDIO_CONFIG_DIR overrides the folder.
#include <filesystem>
#include <string>

#include "app/workspace_registry.hpp"
#include "panels/panels.hpp"
#include "panels/studio_context.hpp"

namespace ss {

struct StudioSettings {
  int window_width = 1280, window_height = 800;
  Workspace workspace = Workspace::Groom;
  // Indexed by the Workspace value.
  ViewSettings view[kWorkspaceCount] = {
      default_view_settings(Workspace::Capture), default_view_settings(Workspace::Groom),
      default_view_settings(Workspace::Fit), default_view_settings(Workspace::Animate),
      default_view_settings(Workspace::Scan)};
  std::string last_directory;
  float ui_scale = 1.f;  // text and widget sizes (high-DPI screens), 0.5 .. 3
  PanelWidths panels;    // side column widths as last dragged
  double autosave_idle_seconds = 2.0;
  double autosave_interval_seconds = 30.0;
};

std::filesystem::path default_config_dir();
// Reads settings; a missing file gives defaults, a damaged one gives defaults and `warning`.
StudioSettings load_settings(const std::filesystem::path& dir, std::string* warning);
// Writes atomically; throws FileError on failure.
void save_settings(const std::filesystem::path& dir, const StudioSettings& settings);

}  // namespace ss
