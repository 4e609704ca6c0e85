// An ImGui file dialog: browse folders, pick or type a file name, confirm overwrites.
#include <algorithm>
#include <system_error>
#include <vector>

#include "core/io/file_formats.hpp"
#include "panels/panels.hpp"

namespace ss {

namespace {

// Whether the dialog lists a file: one of its extensions, or any file when it has none.
bool shows_file(const FileDialogState& st, const std::filesystem::path& path) {
  if (!st.extensions.empty()) {
    const std::string ext = lower_extension(path);
    return std::find(st.extensions.begin(), st.extensions.end(), ext) != st.extensions.end();
  }
  return st.extension.empty() || path.extension() == st.extension;
}

}  // namespace

void open_file_dialog(FileDialogState& state, std::string title, bool saving, std::string extension,
                      std::function<void(const std::filesystem::path&)> on_accept) {
  state.open = true;
  state.saving = saving;
  state.title = std::move(title);
  state.extension = std::move(extension);
  state.pick_folder = false;
  state.extensions.clear();
  state.on_accept = std::move(on_accept);
  state.error.clear();
  std::error_code ec;
  if (state.directory.empty() || !std::filesystem::is_directory(state.directory, ec))
    state.directory = std::filesystem::current_path(ec);
  if (saving && state.file_name.empty()) state.file_name = "untitled" + state.extension;
}

void open_import_file_dialog(FileDialogState& state,
                             std::function<void(const std::filesystem::path&)> on_accept) {
  open_file_dialog(state, "Import a mesh or strands", false, "", std::move(on_accept));
  for (const FileFormat& f : file_formats())
    if (f.reads_mesh || f.reads_strands) state.extensions.push_back(f.extension);
}

void open_export_file_dialog(FileDialogState& state, std::string title,
                             std::function<void(const std::filesystem::path&)> on_accept) {
  open_file_dialog(state, std::move(title), true, ".glb", std::move(on_accept));
  for (const FileFormat& f : file_formats())
    if (f.writes_scene) state.extensions.push_back(f.extension);
}

void open_folder_dialog(FileDialogState& state, std::string title,
                        std::function<void(const std::filesystem::path&)> on_accept) {
  open_file_dialog(state, std::move(title), false, "", std::move(on_accept));
  state.pick_folder = true;
  state.file_name.clear();
}

void draw_file_dialog(FileDialogState& st) {
  if (!st.open) return;
  const char* popup = "##file_dialog";
  if (!ImGui::IsPopupOpen(popup)) ImGui::OpenPopup(popup);
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowSize(
      ImVec2(std::min(640.f, display.x - 40), std::min(460.f, display.y - 40)));
  ImGui::SetNextWindowPos(ImVec2(display.x * 0.5f, display.y * 0.5f), ImGuiCond_Always,
                          ImVec2(0.5f, 0.5f));
  if (!ImGui::BeginPopupModal(popup, nullptr,
                              ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoTitleBar))
    return;
  ImGui::TextUnformatted(st.title.c_str());
  ImGui::Separator();
  if (ImGui::Button("Up") && st.directory.has_parent_path())
    st.directory = st.directory.parent_path();
  ImGui::SameLine();
  char dir[1024];
  std::snprintf(dir, sizeof(dir), "%s", st.directory.string().c_str());
  ImGui::SetNextItemWidth(-1);
  if (ImGui::InputText("##dir", dir, sizeof(dir), ImGuiInputTextFlags_EnterReturnsTrue)) {
    std::error_code ec;
    if (std::filesystem::is_directory(dir, ec))
      st.directory = dir;
    else
      st.error = std::string(dir) + ": not a folder";
  }

  struct Entry {
    std::string name;
    bool folder;
  };
  std::vector<Entry> entries;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(st.directory, ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    std::error_code type_ec;
    const bool folder = it->is_directory(type_ec);
    if (folder || (!st.pick_folder && shows_file(st, it->path())))
      entries.push_back({name, folder});
  }
  if (ec) st.error = st.directory.string() + ": " + ec.message();
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.folder != b.folder ? a.folder : a.name < b.name;
  });
  const float footer = ImGui::GetFrameHeightWithSpacing() * 3;
  if (ImGui::BeginChild("##entries", ImVec2(0, -footer), true)) {
    for (const Entry& e : entries) {
      const std::string label = (e.folder ? "[dir] " : "      ") + e.name;
      if (ImGui::Selectable(label.c_str(), !e.folder && st.file_name == e.name,
                            ImGuiSelectableFlags_AllowDoubleClick)) {
        if (e.folder) {
          st.directory /= e.name;
        } else {
          st.file_name = e.name;
          if (ImGui::IsMouseDoubleClicked(0) && !st.saving) {
            st.open = false;
            ImGui::CloseCurrentPopup();
            if (st.on_accept) st.on_accept(st.directory / st.file_name);
          }
        }
      }
    }
  }
  ImGui::EndChild();
  if (st.pick_folder) {
    ImGui::TextWrapped("Open accepts %s", st.directory.string().c_str());
  } else {
    char name[512];
    std::snprintf(name, sizeof(name), "%s", st.file_name.c_str());
    ImGui::SetNextItemWidth(-1);
    if (ImGui::InputText("##name", name, sizeof(name))) st.file_name = name;
  }
  if (!st.error.empty()) ImGui::TextColored(ImVec4(1, 0.45f, 0.4f, 1), "%s", st.error.c_str());
  const bool accept = ImGui::Button(st.saving ? "Save" : "Open", ImVec2(100, 0));
  ImGui::SameLine();
  const bool cancel = ImGui::Button("Cancel", ImVec2(100, 0)) ||
                      ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape));
  if (accept && st.open && st.pick_folder) {
    st.open = false;
    ImGui::CloseCurrentPopup();
    if (st.on_accept) st.on_accept(st.directory);
  } else if (accept && st.open) {
    std::filesystem::path path = st.directory / st.file_name;
    if (st.file_name.empty()) {
      st.error = "type a file name";
    } else if (!st.saving && !std::filesystem::is_regular_file(path, ec)) {
      st.error = path.string() + ": no such file";
    } else {
      // A name without one of the dialog's extensions gets the default one.
      if (st.saving && !st.extension.empty() && !shows_file(st, path)) path += st.extension;
      st.open = false;
      ImGui::CloseCurrentPopup();
      if (st.on_accept) st.on_accept(path);
    }
  }
  if (cancel && st.open) {
    st.open = false;
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

}  // namespace ss
