#include "app/workspace_registry.hpp"

#include "app/workspaces/animate_workspace.hpp"
#include "app/workspaces/capture_workspace.hpp"
#include "app/workspaces/fit_workspace.hpp"
#include "app/workspaces/groom_workspace.hpp"
#include "app/workspaces/scan_workspace.hpp"

namespace ss {

namespace {

template <class T>
std::unique_ptr<WorkspaceModule> make(WorkspaceHost& host) {
  return std::make_unique<T>(host);
}

}  // namespace

const std::vector<WorkspaceEntry>& workspace_registry() {
  static const std::vector<WorkspaceEntry> registry = {
      {&CaptureWorkspace::kInfo, make<CaptureWorkspace>, CaptureWorkspace::view_defaults},
      {&ScanWorkspace::kInfo, make<ScanWorkspace>, ScanWorkspace::view_defaults},
      {&GroomWorkspace::kInfo, make<GroomWorkspace>, GroomWorkspace::view_defaults},
      {&FitWorkspace::kInfo, make<FitWorkspace>, FitWorkspace::view_defaults},
      {&AnimateWorkspace::kInfo, make<AnimateWorkspace>, AnimateWorkspace::view_defaults},
  };
  return registry;
}

const WorkspaceInfo& workspace_info(Workspace w) {
  for (const WorkspaceEntry& e : workspace_registry())
    if (e.info->id == w) return *e.info;
  return *workspace_registry().front().info;
}

const char* workspace_name(Workspace w) {
  return workspace_info(w).name;
}
const char* workspace_id(Workspace w) {
  return workspace_info(w).key;
}

bool parse_workspace(const std::string& id, Workspace* w) {
  for (const WorkspaceEntry& e : workspace_registry())
    if (id == e.info->key) return *w = e.info->id, true;
  return false;
}

std::string workspace_key_list() {
  std::string out;
  const auto& r = workspace_registry();
  for (std::size_t i = 0; i < r.size(); ++i)
    out += (i == 0 ? "" : i + 1 == r.size() ? " or " : ", ") + std::string(r[i].info->key);
  return out;
}

std::vector<Workspace> all_workspaces() {
  std::vector<Workspace> out;
  for (const WorkspaceEntry& e : workspace_registry()) out.push_back(e.info->id);
  return out;
}

ViewSettings default_view_settings(Workspace w) {
  for (const WorkspaceEntry& e : workspace_registry())
    if (e.info->id == w) return e.view_defaults();
  return {};
}

}  // namespace ss
