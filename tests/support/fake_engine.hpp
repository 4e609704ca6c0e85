#pragma once
// A render engine that draws nothing and counts what it was asked: the studio and its
// workspaces run against it without an OpenGL context.
#include "render/engine.hpp"

namespace ss::test {

class FakeEngine final : public RenderEngine {
 public:
  void render(const Scene& scene, const ViewCamera&, const ViewSettings&) override {
    ++renders;
    last_scene = &scene;
  }
  std::uintptr_t color_texture() const override { return 0; }
  Image8 read_pixels() const override { return {}; }
  const FrameStats& stats() const override { return stats_; }
  void wait_idle() const override {}
  std::uintptr_t image_texture(const std::string&, const Image8&, std::uint64_t) override {
    return 0;
  }
  void collect_garbage(const Scene&) override { ++garbage_collections; }

  int renders = 0, garbage_collections = 0;
  const Scene* last_scene = nullptr;

 private:
  FrameStats stats_;
};

}  // namespace ss::test
