#pragma once
// The one OpenGL loader of Strand Studio. Every GL function is a pointer filled by load_gl() from a
// platform lookup (glfwGetProcAddress for the window, OSMesaGetProcAddress headless). Calls such as
// glClear(...) expand to those pointers, so nothing binds to an exported GL symbol: libGL and
// libOSMesa can live in one process without calls reaching the wrong library.
#include <GL/glcorearb.h>

#include "render/gl/proc_lookup.hpp"

namespace ss::gl {

#define SS_GL(name, type) extern type ss_##name;
#include "render/gl/gl_functions.inc"
#undef SS_GL

}  // namespace ss::gl

#include "render/gl/gl_macros.inc"
