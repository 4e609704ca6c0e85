#include "render/gui_backend.hpp"

#include <imgui_impl_opengl3.h>

#include <algorithm>

#include "render/gl/gl_loader.hpp"

namespace ss {

bool gui_backend_init() {
  return ImGui_ImplOpenGL3_Init("#version 330 core");
}
void gui_backend_shutdown() {
  ImGui_ImplOpenGL3_Shutdown();
}
void gui_backend_new_frame() {
  ImGui_ImplOpenGL3_NewFrame();
}

void gui_backend_render(ImDrawData* draw_data, int width, int height) {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, width, height);
  glClearColor(0.08f, 0.08f, 0.09f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  ImGui_ImplOpenGL3_RenderDrawData(draw_data);
}

Image8 read_default_framebuffer(int width, int height) {
  Image8 image;
  image.width = width;
  image.height = height;
  image.channels = 4;
  image.pixels.resize(static_cast<std::size_t>(width) * height * 4);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glFinish();
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, image.pixels.data());
  const std::size_t row = static_cast<std::size_t>(width) * 4;
  for (int y = 0; y < height / 2; ++y)
    std::swap_ranges(image.pixels.begin() + y * row, image.pixels.begin() + (y + 1) * row,
                     image.pixels.begin() + (height - 1 - y) * row);
  // The window's alpha channel is whatever the blend left; snapshots are opaque.
  for (std::size_t i = 3; i < image.pixels.size(); i += 4) image.pixels[i] = 255;
  return image;
}

}  // namespace ss
