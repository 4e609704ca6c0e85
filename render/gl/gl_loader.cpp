#include "render/gl/gl_loader.hpp"

#include <cstring>

namespace ss::gl {

#define SS_GL(name, type) type ss_##name = nullptr;
#include "render/gl/gl_functions.inc"
#undef SS_GL

const char* load_gl(ProcLookup lookup) {
  const char* missing = nullptr;
#define SS_GL(name, type)                            \
  ss_##name = reinterpret_cast<type>(lookup(#name)); \
  if (!ss_##name && !missing && std::strcmp(#name, "glClipControl") != 0) missing = #name;
#include "render/gl/gl_functions.inc"
#undef SS_GL
  return missing;
}

std::string renderer_description() {
  if (!ss_glGetString) return "no OpenGL context";
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(renderer ? renderer : "?") + ", OpenGL " + (version ? version : "?");
}

}  // namespace ss::gl
