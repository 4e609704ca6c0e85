#pragma once
// Keyboard shortcuts as tables: each entry names a key chord, what it does (for the F1 overlay)
// and the command it runs, so the key handling and the help read one list.
#include <array>
#include <functional>
#include <string>
#include <vector>

namespace ss {

// The keys the studio binds. The platform layer maps each to its native key index
// (ImGuiIO::KeysDown); headless runs leave them unbound.
enum class Key {
  F,
  F1,
  N,
  O,
  S,
  Q,
  B,
  D,
  G,
  M,
  R,
  W,
  X,
  Y,
  Z,
  Delete,
  Home,
  Keypad1,
  Keypad3,
  Keypad7,
  Digit1,
  Digit2,
  Digit3,
  Digit4,
  Digit5,
  Count
};
constexpr int kKeyCount = static_cast<int>(Key::Count);
// "F", "F1", "Delete", "Numpad 1", "1", ...
const char* key_label(Key key);

struct KeyBindings {
  std::array<int, kKeyCount> native;  // -1: unbound
  KeyBindings() { native.fill(-1); }
  int operator[](Key key) const { return native[static_cast<std::size_t>(key)]; }
  int& operator[](Key key) { return native[static_cast<std::size_t>(key)]; }
};

// Where a shortcut applies: anywhere in the window (no text field or dialog has the keys), or
// only while the mouse is over the viewport.
enum class ShortcutScope { Window, Viewport };

struct Shortcut {
  std::string id;  // "save", "groom.draw": how menus find the chord they show
  Key key;
  bool ctrl = false, shift = false;  // exactly these modifiers (Alt never)
  ShortcutScope scope = ShortcutScope::Window;
  std::string action;  // what it does, as the help overlay says it
  std::function<void()> run;
  std::function<bool()> enabled;  // empty: always; a disabled entry lets the next one match
};

// "Ctrl+Shift+S", "Numpad 1", ...
std::string chord_label(const Shortcut& shortcut);

// The chord of the entry `id` in `table` ("Ctrl+S"), for a menu item's hint; "" when absent.
std::string chord_of(const std::vector<Shortcut>& table, const std::string& id);

// What the keyboard did this frame, from ImGui's state (or a test's).
struct KeyEvent {
  Key key;
  bool ctrl = false, shift = false, alt = false;
  bool over_viewport = false;
};

// The first entry of `tables` (in order) whose chord and scope match `event` and that is enabled;
// nullptr when none does.
const Shortcut* match_shortcut(const std::vector<const std::vector<Shortcut>*>& tables,
                               const KeyEvent& event);

// Keys pressed this frame (bound ones only), with the modifiers held.
std::vector<KeyEvent> pressed_keys(const KeyBindings& keys, bool over_viewport);

}  // namespace ss
