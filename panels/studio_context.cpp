#include "panels/studio_context.hpp"

#include <imgui.h>

namespace ss {

bool key_pressed(int native_key) {
  return native_key >= 0 && ImGui::IsKeyPressed(native_key, false);
}

const char* workspace_name(Workspace w) {
  switch (w) {
    case Workspace::Capture:
      return "Capture";
    case Workspace::Groom:
      return "Groom";
    case Workspace::Fit:
      return "Fit";
    case Workspace::Animate:
      return "Animate";
    case Workspace::Scan:
      return "Scan";
  }
  return "Capture";
}

const char* workspace_id(Workspace w) {
  switch (w) {
    case Workspace::Capture:
      return "capture";
    case Workspace::Groom:
      return "groom";
    case Workspace::Fit:
      return "fit";
    case Workspace::Animate:
      return "animate";
    case Workspace::Scan:
      return "scan";
  }
  return "capture";
}

bool parse_workspace(const std::string& id, Workspace* w) {
  for (Workspace k : kWorkspaces)
    if (id == workspace_id(k)) return *w = k, true;
  return false;
}

ViewSettings default_view_settings(Workspace w) {
  ViewSettings s;
  switch (w) {
    case Workspace::Capture:
      s.show_cameras = true;
      s.show_guides = false;
      break;
    case Workspace::Groom:
      s.show_cameras = false;
      s.show_guides = true;
      s.strand_style = StrandStyle::Ribbons;
      break;
    case Workspace::Fit:
      s.show_cameras = true;
      s.show_guides = false;
      s.strand_color = StrandColorMode::Direction;
      break;
    case Workspace::Animate:
      s.show_cameras = false;
      s.show_guides = false;
      s.strand_color = StrandColorMode::RootToTip;
      break;
    case Workspace::Scan:
      s.show_cameras = false;
      s.show_guides = false;
      break;
  }
  return s;
}

}  // namespace ss
