#include "panels/shortcuts.hpp"

#include <imgui.h>

namespace ss {

const char* key_label(Key key) {
  static constexpr const char* kLabels[kKeyCount] = {
      "F", "F1", "N",      "O",    "S",        "Q",        "B",        "D", "G", "M", "R", "W", "X",
      "Y", "Z",  "Delete", "Home", "Numpad 1", "Numpad 3", "Numpad 7", "1", "2", "3", "4", "5"};
  const int i = static_cast<int>(key);
  return i >= 0 && i < kKeyCount ? kLabels[i] : "?";
}

std::string chord_label(const Shortcut& s) {
  std::string out;
  if (s.ctrl) out += "Ctrl+";
  if (s.shift) out += "Shift+";
  return out + key_label(s.key);
}

std::string chord_of(const std::vector<Shortcut>& table, const std::string& id) {
  for (const Shortcut& s : table)
    if (s.id == id) return chord_label(s);
  return {};
}

const Shortcut* match_shortcut(const std::vector<const std::vector<Shortcut>*>& tables,
                               const KeyEvent& e) {
  if (e.alt) return nullptr;
  for (const std::vector<Shortcut>* table : tables)
    for (const Shortcut& s : *table) {
      if (s.key != e.key || s.ctrl != e.ctrl || s.shift != e.shift) continue;
      if (s.scope == ShortcutScope::Viewport && !e.over_viewport) continue;
      if (s.enabled && !s.enabled()) continue;
      return &s;
    }
  return nullptr;
}

std::vector<KeyEvent> pressed_keys(const KeyBindings& keys, bool over_viewport) {
  const ImGuiIO& io = ImGui::GetIO();
  std::vector<KeyEvent> out;
  for (int i = 0; i < kKeyCount; ++i) {
    const int native = keys.native[static_cast<std::size_t>(i)];
    if (native < 0 || !ImGui::IsKeyPressed(native, false)) continue;
    out.push_back({static_cast<Key>(i), io.KeyCtrl, io.KeyShift, io.KeyAlt, over_viewport});
  }
  return out;
}

}  // namespace ss
