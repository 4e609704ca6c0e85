// OSMesa offscreen context. osmesa.h brings GL/gl.h, so this file stays away from the loader's
// header (its macros would rewrite gl.h's prototypes) and makes no GL call itself.
#include <GL/osmesa.h>

#include <stdexcept>
#include <vector>

#include "render/offscreen/offscreen_context.hpp"

namespace ss {

namespace {

void* osmesa_lookup(const char* name) {
  return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
}

class OSMesaOffscreenContext final : public OffscreenContext {
 public:
  OSMesaOffscreenContext() {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_STENCIL_BITS,
                           8,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    context_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!context_)
      throw std::runtime_error("OSMesa could not create a GL 3.3 core-profile context");
  }
  ~OSMesaOffscreenContext() override {
    if (context_) OSMesaDestroyContext(context_);
  }

  bool make_current(int width, int height) override {
    if (width <= 0 || height <= 0) return false;
    buffer_.assign(static_cast<std::size_t>(width) * height, 0u);
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, width, height)) return false;
    if (!loaded_) {
      if (const char* missing = gl::load_gl(&osmesa_lookup))
        throw std::runtime_error(std::string("OSMesa lacks the GL function ") + missing);
      loaded_ = true;
      description_ = gl::renderer_description();
    }
    return true;
  }
  gl::ProcLookup proc_lookup() const override { return &osmesa_lookup; }
  std::string description() const override { return description_; }

 private:
  OSMesaContext context_ = nullptr;
  std::vector<unsigned> buffer_;
  bool loaded_ = false;
  std::string description_;
};

}  // namespace

std::unique_ptr<OffscreenContext> create_offscreen_context(int width, int height) {
  auto context = std::make_unique<OSMesaOffscreenContext>();
  if (!context->make_current(width, height))
    throw std::runtime_error("OSMesa could not make its context current");
  return context;
}

}  // namespace ss
