#pragma once
// An offscreen OpenGL context (no window, no display). OSMesa implements it today; an EGL
// implementation can slot in behind the same interface once Mesa drops OSMesa.
#include "render/gl/proc_lookup.hpp"

#include <memory>
#include <string>

namespace ss {

class OffscreenContext {
 public:
  virtual ~OffscreenContext() = default;
  // Makes the context current on this thread with a default framebuffer of width x height.
  virtual bool make_current(int width, int height) = 0;
  virtual gl::ProcLookup proc_lookup() const = 0;
  // "Mesa llvmpipe 4.5 (Core Profile)" style description, filled once current.
  virtual std::string description() const = 0;
};

// Creates an OSMesa core-profile context (asks for 3.3, accepts any later version) and loads the GL
// functions through OSMesaGetProcAddress. Throws std::runtime_error with the reason on failure.
std::unique_ptr<OffscreenContext> create_offscreen_context(int width, int height);

}  // namespace ss
