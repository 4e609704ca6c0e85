#include "app/gui_frame.hpp"

namespace ss {

ImGuiContext* create_gui_context() {
  IMGUI_CHECKVERSION();
  ImGuiContext* context = ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.LogFilename = nullptr;
  ImGui::StyleColorsDark();
  ImGuiStyle& style = ImGui::GetStyle();
  style.WindowRounding = 0.f;
  style.FrameRounding = 2.f;
  style.WindowBorderSize = 1.f;
  style.Colors[ImGuiCol_WindowBg] = ImVec4(0.13f, 0.135f, 0.145f, 1.f);
  style.Colors[ImGuiCol_TitleBgActive] = ImVec4(0.20f, 0.30f, 0.42f, 1.f);
  return context;
}

}  // namespace ss
