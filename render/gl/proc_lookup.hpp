#pragma once
// The loader's entry point without any GL header, for code that must include a platform GL header
// of its own (osmesa.h brings GL/gl.h).
#include <string>

namespace ss::gl {

using ProcLookup = void* (*)(const char* name);

// Fills every GL function pointer through `lookup`. Returns the name of the first entry point it
// could not find, or nullptr when all were found. glClipControl (GL 4.5) is optional.
const char* load_gl(ProcLookup lookup);
// "<renderer>, OpenGL <version>" of the current context, through the loaded pointers.
std::string renderer_description();

}  // namespace ss::gl
