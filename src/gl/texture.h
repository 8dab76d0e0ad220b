// The GL texture renderers (vvis manual 6.1, 6.1.1) and their registration.
//  - `texture`: three stacks of pre-classified RGBA slices (slices.h), fixed-function
//    drawing, blended back to front with GL_ONE, GL_ONE_MINUS_SRC_ALPHA.
//  - `texture-preint`: slabs between neighbouring slices from classify's pre-integration
//    table in a GLSL 1.20 fragment shader (shaders/preint.frag) reading the front and back
//    densities; with settings.textures.gradient_aware the CPU integrates each slab of the
//    2D TF exactly instead (vvis's slower mode) and the slabs are drawn like `texture`.
// Opacity follows the view: a slice stands for the slab length a ray crosses,
// slab / |cos theta|; a stack is re-classified when that length (or the headlight, for a
// lit TF) moves by more than settings.textures.tolerance from what it was built for.
#pragma once

#include <memory>

#include "gl/context.h"
#include "gl/stacks.h"

namespace vvis::gl {

std::unique_ptr<Renderer> make_texture_renderer(std::shared_ptr<Context> context);
std::unique_ptr<Renderer> make_texture_preint_renderer(std::shared_ptr<Context> context);

// A CPU renderer whose image is uploaded to GL as a texture, drawn, and read back (what the
// viewer does with it): `--backend egl|osmesa` with a CPU renderer.
std::unique_ptr<Renderer> make_uploading_renderer(std::unique_ptr<Renderer> cpu,
                                                  std::shared_ptr<Context> context);

// Adds `texture` and `texture-preint` to the registry (backend "gl"); they draw with
// shared_context(). Idempotent.
void register_gl_renderers();

}  // namespace vvis::gl
