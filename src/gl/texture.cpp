#include "gl/texture.h"

#include <chrono>
#include <vector>

#include "cpu/registry.h"

namespace vvis::gl {

namespace {

// One axis' slices: RGBA textures classified for (delta_ray, light).
struct RgbaStack {
    StackGeometry g;
    std::vector<Texture> textures;
    std::string format;
    double delta_ray = 0;
    Vec3 light;
    bool gradient_aware = false, forward_positive = false;
    int64_t bytes = 0;
};

class TextureRenderer : public StackRenderer {
  public:
    TextureRenderer(std::shared_ptr<Context> c, bool gradient_aware_mode)
        : StackRenderer(std::move(c)), slab_mode_(gradient_aware_mode) {}
    ~TextureRenderer() override {
        context_->make_current();
        clear();
    }
    std::string name() const override { return slab_mode_ ? "texture-preint" : "texture"; }

  protected:
    void prepare(const Scene& scene, const Camera& camera, const RenderSettings& s, int axis,
                 RenderStats* stats) override {
        const StackGeometry g = stack_geometry(scene, axis, s.textures.size, s.textures.slices);
        check_limits(g, texel_bytes(s.textures.format), 4,
                     stacks_[size_t(axis)] ? stacks_[size_t(axis)]->bytes : 0);
        const double delta = ray_slab_length(g, camera);
        const Vec3 light = camera.light();
        const bool lit = scene.classification->needs_normals();
        const double f[3] = {camera.forward.x, camera.forward.y, camera.forward.z};
        auto& st = stacks_[size_t(axis)];
        // Slab integrals run front to back, so they depend on the side the view is on.
        if (st && st->g.slices == g.slices && st->g.size_u == g.size_u &&
            st->format == s.textures.format && st->gradient_aware == slab_mode_ &&
            (!slab_mode_ || st->forward_positive == (f[axis] > 0)) &&
            !outside_tolerance(st->delta_ray, st->light, delta, light, lit, s.textures.tolerance))
            return;
        st = std::make_unique<RgbaStack>();
        st->g = g;
        st->format = s.textures.format;
        st->delta_ray = delta;
        st->light = light;
        st->gradient_aware = slab_mode_;
        st->forward_positive = f[axis] > 0;
        const int count = slab_mode_ ? g.slices - 1 : g.slices;
        std::vector<float> texels(4 * g.texels());
        const GLenum internal = internal_format(s.textures.format);
        SliceShading shading{delta, light};
        for (int m = 0; m < count; ++m) {
            if (slab_mode_) {
                // The slab from slice m to m+1, integrated from the side facing the eye.
                const int front = st->forward_positive ? m : m + 1;
                integrate_slab(scene, g, front, st->forward_positive ? m + 1 : m, shading,
                               texels.data());
            } else {
                classify_slice(scene, g, m, shading, texels.data());
            }
            st->textures.push_back(Texture::create());
            upload_slice(st->textures.back().name(), g, internal, GL_RGBA, texels.data());
        }
        check_gl("texture upload");
        st->bytes = int64_t(count) * int64_t(g.texels()) * texel_bytes(s.textures.format);
        stats->texture_bytes_built += st->bytes;
        stats->samples += int64_t(count) * int64_t(g.texels());
    }

    void draw(const Scene&, const Camera& camera, const RenderSettings&, int axis,
              RenderStats* stats) override {
        const RgbaStack& st = *stacks_[size_t(axis)];
        glEnable(GL_TEXTURE_2D);
        glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
        if (!slab_mode_) {
            for (int m : back_to_front(st.g, camera)) {
                glBindTexture(GL_TEXTURE_2D, st.textures[size_t(m)].name());
                draw_slice_quad(st.g, m);
                ++stats->slices_drawn;
            }
        } else {
            // Slab m spans slices m and m+1; draw it at its front slice.
            for (int m : back_to_front(st.g, camera)) {
                const int slab = st.forward_positive ? m : m - 1;
                if (slab < 0 || slab >= st.g.slices - 1) continue;
                glBindTexture(GL_TEXTURE_2D, st.textures[size_t(slab)].name());
                draw_slice_quad(st.g, m);
                ++stats->slices_drawn;
            }
        }
        glBindTexture(GL_TEXTURE_2D, 0);
        glDisable(GL_TEXTURE_2D);
    }

    int64_t bytes(int axis) const override {
        return stacks_[size_t(axis)] ? stacks_[size_t(axis)]->bytes : 0;
    }
    void clear() override {
        for (auto& s : stacks_) s.reset();
    }

  private:
    bool slab_mode_;
    std::array<std::unique_ptr<RgbaStack>, 3> stacks_;
};

}  // namespace

std::unique_ptr<Renderer> make_texture_renderer(std::shared_ptr<Context> context) {
    return std::make_unique<TextureRenderer>(std::move(context), false);
}

std::unique_ptr<Renderer> make_gradient_aware_renderer(std::shared_ptr<Context> context) {
    return std::make_unique<TextureRenderer>(std::move(context), true);
}

}  // namespace vvis::gl
