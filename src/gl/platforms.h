// The platform constructors behind create_headless_context (internal to src/gl).
#pragma once

#include <memory>
#include <string>

#include "gl/context.h"

namespace vvis::gl {

enum class EglPlatform { Auto, Surfaceless, Device };
std::unique_ptr<Context> make_egl_context(EglPlatform platform, int device);
std::unique_ptr<Context> make_osmesa_context();

}  // namespace vvis::gl
