#pragma once
// The one place the studio's workspaces are registered: their names, keys and summaries, the
// order of the workspace bar (the order of the work) and the module each one is.
#include <memory>
#include <string>
#include <vector>

#include "app/workspace_host.hpp"
#include "panels/workspace_module.hpp"
#include "render/engine.hpp"

namespace ss {

struct WorkspaceEntry {
  const WorkspaceInfo* info;
  std::unique_ptr<WorkspaceModule> (*make)(WorkspaceHost& host);
  ViewSettings (*view_defaults)();  // what the viewport shows there at first
};

// Every workspace, in the order of the workspace bar and of the Ctrl+digit shortcuts.
const std::vector<WorkspaceEntry>& workspace_registry();

const WorkspaceInfo& workspace_info(Workspace w);
const char* workspace_name(Workspace w);  // "Capture" ...
const char* workspace_id(Workspace w);    // "capture" ...
bool parse_workspace(const std::string& id, Workspace* w);
// "capture, scan, groom, fit or animate": the keys, for help texts and errors.
std::string workspace_key_list();
std::vector<Workspace> all_workspaces();
ViewSettings default_view_settings(Workspace w);

}  // namespace ss
