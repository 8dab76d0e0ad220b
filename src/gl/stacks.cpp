#include "gl/stacks.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "core/error.h"
#include "core/memory.h"

namespace vvis::gl {

namespace {
double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

StackRenderer::StackRenderer(std::shared_ptr<Context> context) : context_(std::move(context)) {}

StackRenderer::~StackRenderer() {
    // Subclasses' textures are gone by now; the framebuffers need the context current.
    context_->make_current();
    for (auto& f : framebuffers_) f.reset();
}

int StackRenderer::texel_bytes(const std::string& format) {
    if (format == "rgba4") return 2;
    if (format == "rgba16f") return 8;
    return 4;
}

GLenum StackRenderer::internal_format(const std::string& format) {
    if (format == "rgba4") return GL_RGBA4;
    if (format == "rgba16f") return GL_RGBA16F;
    return GL_RGBA8;
}

Framebuffer& StackRenderer::framebuffer(int slot, int width, int height) {
    auto& f = framebuffers_[size_t(slot)];
    if (!f || f->width() != width || f->height() != height)
        f = std::make_unique<Framebuffer>(width, height);
    return *f;
}

void StackRenderer::check_limits(const StackGeometry& g, int texel_bytes, int scratch_floats,
                                 int64_t replaced_bytes) const {
    const int limit = context_->info().max_texture_size;
    if (limit > 0 && std::max(g.size_u, g.size_v) > limit)
        throw InputError("settings", "texture-size",
                         std::to_string(std::max(g.size_u, g.size_v)) +
                             " exceeds this GL's MAX_TEXTURE_SIZE " + std::to_string(limit));
    const double texels = double(g.size_u) * double(g.size_v);
    const double bytes = texels * (double(g.slices) * texel_bytes + 4.0 * scratch_floats);
    const double available = double(available_memory_bytes()) + double(replaced_bytes);
    if (bytes > 0.5 * available) {
        char text[300];
        std::snprintf(text, sizeof text,
                      "a stack of %d slices of %d x %d texels needs %.3g GiB, more than half of "
                      "the %.3g GiB of memory available: lower --texture-size or --slices",
                      g.slices, g.size_u, g.size_v, bytes / 1073741824.0, available / 1073741824.0);
        throw InputError("settings", "texture-size", text);
    }
}

std::vector<int> StackRenderer::back_to_front(const StackGeometry& g, const Camera& camera) {
    std::vector<int> order(size_t(g.slices));
    std::iota(order.begin(), order.end(), 0);
    const double f[3] = {camera.forward.x, camera.forward.y, camera.forward.z};
    if (!camera.perspective) {
        // Looking towards +axis: the far slices have the high indices.
        if (f[g.axis] > 0) std::reverse(order.begin(), order.end());
        return order;
    }
    const Vec3 eye = eye_position(camera);
    const double e[3] = {eye.x, eye.y, eye.z};
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return std::fabs(g.position(a) - e[g.axis]) > std::fabs(g.position(b) - e[g.axis]);
    });
    return order;
}

void StackRenderer::draw_slice_quad(const StackGeometry& g, int m) {
    const double corner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    glBegin(GL_QUADS);
    for (const auto& c : corner) {
        double w[3];
        w[g.axis] = g.position(m);
        w[g.u] = c[0] * g.extent[g.u];
        w[g.v] = c[1] * g.extent[g.v];
        glMultiTexCoord2d(GL_TEXTURE0, g.texcoord(g.u, w[g.u]), g.texcoord(g.v, w[g.v]));
        glMultiTexCoord3d(GL_TEXTURE1, w[0], w[1], w[2]);
        glVertex3d(w[0], w[1], w[2]);
    }
    glEnd();
}

double StackRenderer::ray_slab_length(const StackGeometry& g, const Camera& camera) {
    const double f[3] = {camera.forward.x, camera.forward.y, camera.forward.z};
    const double c = std::fabs(f[g.axis]);
    // A stack seen edge-on is never drawn with weight; keep the length finite.
    return g.slab() / std::max(c, 1e-6);
}

bool StackRenderer::outside_tolerance(double delta, const Vec3& light, double delta2,
                                      const Vec3& light2, bool lit, double tolerance) {
    if (tolerance <= 0) return false;  // classify once
    if (std::fabs(delta2 / delta - 1) > tolerance) return true;
    if (!lit) return false;
    const double c = std::clamp(light.dot(light2), -1.0, 1.0);
    return std::acos(c) > tolerance;
}

void StackRenderer::upload_slice(GLuint t, const StackGeometry& g, GLenum internal_format,
                                 GLenum format, const float* data) {
    upload_float_texture(t, g.size_u, g.size_v, internal_format, format, data);
}

Image StackRenderer::render(const Scene& scene, const View& view, const RenderSettings& settings,
                            RenderStats* stats) {
    const auto t0 = std::chrono::steady_clock::now();
    view.validate();
    settings.validate();
    RenderStats local;
    RenderStats& st = stats ? *stats : local;
    st = RenderStats{};
    st.renderer = name();
    st.threads =
        int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    context_->make_current();
    if (scene.classification != classification_ || scene.volume != volume_) {
        clear();
        classification_ = scene.classification;
        volume_ = scene.volume;
    }
    const Camera camera = scene_camera(scene, view);
    const StackChoice choice = choose_stacks(camera);
    const int used = settings.textures.stacks;
    double weight[2] = {1, 0};
    if (used == 2) {
        const double c0 = choice.cosine[choice.order[0]], c1 = choice.cosine[choice.order[1]],
                     c2 = choice.cosine[choice.order[2]];
        const double sum = c0 + c1 - 2 * c2;
        weight[0] = sum > 1e-12 ? (c0 - c2) / sum : 0.5;
        weight[1] = 1 - weight[0];
    }
    const auto t_build = std::chrono::steady_clock::now();
    for (int i = 0; i < used; ++i)
        if (weight[i] > 0) prepare(scene, camera, settings, choice.order[i], &st);
    st.classify_ms = ms_since(t_build);
    for (int a = 0; a < 3; ++a) st.texture_bytes += bytes(a);

    const auto t_draw = std::chrono::steady_clock::now();
    Framebuffer& target = framebuffer(0, view.width, view.height);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    const auto draw_into = [&](Framebuffer& fb, int axis) {
        fb.bind();
        glClearColor(0, 0, 0, 0);
        glClear(GL_COLOR_BUFFER_BIT);
        load_camera_matrices(camera, scene.box_max);
        glEnable(GL_BLEND);
        glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);  // premultiplied, back to front
        draw(scene, camera, settings, axis, &st);
        glDisable(GL_BLEND);
    };
    if (used == 1) {
        draw_into(target, choice.order[0]);
    } else {
        for (int i = 0; i < 2; ++i)
            if (weight[i] > 0)
                draw_into(framebuffer(1 + i, view.width, view.height), choice.order[i]);
        target.bind();
        glClearColor(0, 0, 0, 0);
        glClear(GL_COLOR_BUFFER_BIT);
        for (int i = 0; i < 2; ++i)
            if (weight[i] > 0) draw_fullscreen(framebuffers_[size_t(1 + i)]->texture(), weight[i]);
    }
    check_gl(name().c_str());
    glFinish();  // the drawing done, so that the read-back is timed on its own
    const auto t_read = std::chrono::steady_clock::now();
    Image image = target.read();
    st.readback_ms = ms_since(t_read);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    st.render_ms = ms_since(t_draw);
    apply_brightness(image, settings.brightness);
    st.rays = int64_t(view.width) * view.height;
    st.total_ms = ms_since(t0);
    st.setup_ms = st.total_ms - st.render_ms - st.classify_ms;
    return image;
}

}  // namespace vvis::gl
