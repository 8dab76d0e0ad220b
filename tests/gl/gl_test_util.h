// Shared pieces of the GL tests: one context per headless back end for the whole run, and
// scenes small enough for llvmpipe.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>

#include "classify/tf_xml.h"
#include "core/generators.h"
#include "core/metrics.h"
#include "cpu/registry.h"
#include "gl/context.h"
#include "gl/texture.h"

namespace vvis::test {

// The context of a back end, created once; GTEST_SKIP-worthy when missing is *not* the
// rule here: CI has Mesa, so a missing back end fails the test.
inline std::shared_ptr<gl::Context> context_for(const std::string& backend) {
    static std::map<std::string, std::shared_ptr<gl::Context>> contexts;
    auto& c = contexts[backend];
    if (!c) c = gl::create_headless_context(backend);
    return c;
}

inline std::unique_ptr<Renderer> gl_renderer(const std::string& name, const std::string& backend) {
    if (name == "texture") return gl::make_texture_renderer(context_for(backend));
    return gl::make_texture_preint_renderer(context_for(backend));
}

inline View square_view(int size, double azimuth = 0, double elevation = 0) {
    View v;
    v.width = v.height = size;
    v.azimuth = azimuth;
    v.elevation = elevation;
    return v;
}

inline Image render_reference(const Scene& scene, const View& view, RenderSettings s = {}) {
    register_cpu_renderers();
    s.step = 0.25;  // the reference caps it at 1/64 anyway
    return create_renderer("reference")->render(scene, view, s, nullptr);
}

}  // namespace vvis::test
