// The one place src/gl includes the GL API: GLAD's loader, generated at build time from
// Debian's python3-glad (DESIGN.md section 5). Nothing outside src/gl includes this.
#pragma once

#include <glad/gl.h>

#include <string>

namespace vvis::gl {

// Throws std::runtime_error naming `what` when glGetError reports an error.
void check_gl(const char* what);

}  // namespace vvis::gl
