#pragma once
// The ImGui renderer backend (the OpenGL3 backend Debian ships, compiled with our loader) behind
// GL-free calls, so app/ never touches GL directly.
#include <imgui.h>

#include "core/io/png_image.hpp"

namespace ss {

// Initialises the ImGui OpenGL3 backend for the current context (GLSL 330 core).
bool gui_backend_init();
void gui_backend_shutdown();
void gui_backend_new_frame();
// Clears the default framebuffer and draws ImGui's draw data of this frame into it.
void gui_backend_render(ImDrawData* draw_data, int framebuffer_width, int framebuffer_height);
// The default framebuffer as RGBA8, top row first (waits for the GPU).
Image8 read_default_framebuffer(int width, int height);

}  // namespace ss
