#pragma once
// Shared set-up of Dear ImGui for the window and for headless snapshots, so both draw the same.
#include <imgui.h>

namespace ss {

// Creates the ImGui context with the studio's style; no .ini file (the layout is fixed).
ImGuiContext* create_gui_context();

}  // namespace ss
