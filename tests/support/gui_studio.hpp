#pragma once
// A studio with its whole UI on an offscreen context, driven frame by frame through ImGui's
// input as a user would drive it: for tests of viewport tools and the gizmo.
#include <gtest/gtest.h>

#include <memory>

#include "app/gui_frame.hpp"
#include "app/studio.hpp"
#include "render/gui_backend.hpp"
#include "render/offscreen/offscreen_context.hpp"

namespace ss::test {

class GuiStudioTest : public ::testing::Test {
 protected:
  static constexpr int kWidth = 1024, kHeight = 640;

  // The demo `style` in `workspace`, two frames drawn.
  void open(const char* style, Workspace workspace) {
    context_ = create_offscreen_context(kWidth, kHeight);
    gui_ = create_gui_context();
    ASSERT_TRUE(gui_backend_init());
    engine_ = create_gl_engine(std::filesystem::path(SS_SOURCE_DIR) / "resources" / "shaders");
    studio_ = std::make_unique<Studio>(*engine_, StudioOptions{});
    studio_->load_demo_now(style);
    studio_->set_workspace(workspace);
    frame();
    frame();
  }
  void TearDown() override {
    studio_.reset();
    engine_.reset();
    if (gui_) {
      gui_backend_shutdown();
      ImGui::DestroyContext(gui_);
    }
    context_.reset();
  }
  // One frame with the mouse at (x, y) in screen pixels and the left button as given.
  void frame(float x = -1, float y = -1, bool down = false) {
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(kWidth, kHeight);
    io.DeltaTime = 1.f / 60.f;
    io.MousePos = ImVec2(x, y);
    io.MouseDown[0] = down;
    gui_backend_new_frame();
    ImGui::NewFrame();
    studio_->build_ui();
    ImGui::Render();
    gui_backend_render(ImGui::GetDrawData(), kWidth, kHeight);
    studio_->tick(0.0, true);
  }
  // Screen position of a world point in the viewport (orbit view).
  Eigen::Vector2f screen(const Eigen::Vector3f& p) {
    const ViewportState& vp = studio_->viewport();
    const Eigen::Vector3f q = vp.orbit.view(vp.width, vp.height).project(p);
    return {vp.screen_x + q.x(), vp.screen_y + q.y()};
  }

  std::unique_ptr<OffscreenContext> context_;
  ImGuiContext* gui_ = nullptr;
  std::unique_ptr<RenderEngine> engine_;
  std::unique_ptr<Studio> studio_;
};

}  // namespace ss::test
