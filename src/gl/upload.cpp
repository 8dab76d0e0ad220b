// CPU renderers on GL (DESIGN section 5): the CPU image is uploaded as a float texture,
// drawn over the viewport into a float framebuffer and read back, so the file written is
// the CPU image bit for bit (the viewer uploads RGBA8, lossless for 8-bit content).
#include <chrono>

#include "cpu/registry.h"
#include "gl/texture.h"

namespace vvis::gl {

namespace {

class UploadingRenderer : public Renderer {
  public:
    UploadingRenderer(std::unique_ptr<Renderer> cpu, std::shared_ptr<Context> context)
        : cpu_(std::move(cpu)), context_(std::move(context)) {}
    ~UploadingRenderer() override {
        context_->make_current();
        framebuffer_.reset();
    }
    std::string name() const override { return cpu_->name(); }
    bool needs_gradients() const override { return cpu_->needs_gradients(); }
    Image render(const Scene& scene, const View& view, const RenderSettings& settings,
                 RenderStats* stats) override {
        RenderStats local;
        RenderStats& st = stats ? *stats : local;
        const Image cpu_image = cpu_->render(scene, view, settings, &st);
        const auto t0 = std::chrono::steady_clock::now();
        context_->make_current();
        if (!framebuffer_ || framebuffer_->width() != view.width ||
            framebuffer_->height() != view.height)
            framebuffer_ = std::make_unique<Framebuffer>(view.width, view.height);
        framebuffer_->bind();
        glClearColor(0, 0, 0, 0);
        glClear(GL_COLOR_BUFFER_BIT);
        const Texture t = upload_image(cpu_image, /*exact=*/true);
        draw_fullscreen(t.name());
        glFinish();
        const auto t_read = std::chrono::steady_clock::now();
        Image image = framebuffer_->read();
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        const auto t1 = std::chrono::steady_clock::now();
        const double ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
        st.readback_ms = std::chrono::duration<double, std::milli>(t1 - t_read).count();
        st.render_ms += ms;
        st.total_ms += ms;
        st.texture_bytes = st.texture_bytes_built = int64_t(16) * view.width * view.height;
        return image;
    }

  private:
    std::unique_ptr<Renderer> cpu_;
    std::shared_ptr<Context> context_;
    std::unique_ptr<Framebuffer> framebuffer_;
};

}  // namespace

std::unique_ptr<Renderer> make_uploading_renderer(std::unique_ptr<Renderer> cpu,
                                                  std::shared_ptr<Context> context) {
    return std::make_unique<UploadingRenderer>(std::move(cpu), std::move(context));
}

void register_gl_renderers() {
    register_renderer({"texture",
                       "three axis-aligned stacks of pre-classified RGBA slices (GL, vvis "
                       "manual 6.1); --stacks 2 blends the two best",
                       "gl", [] { return make_texture_renderer(shared_context()); }});
    register_renderer({"texture-preint",
                       "slabs between slices from the pre-integration table in a shader (GL, "
                       "vvis manual 6.1.1); --gradient-aware integrates the 2D TF on the CPU",
                       "gl", [] { return make_texture_preint_renderer(shared_context()); }});
}

}  // namespace vvis::gl
