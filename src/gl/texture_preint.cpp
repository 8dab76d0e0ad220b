// texture-preint: density slices + classify's pre-integration table in shaders/preint.frag.
#include <cmath>
#include <vector>

#include "gl/shader_sources.h"
#include "gl/texture.h"

namespace vvis::gl {

std::unique_ptr<Renderer> make_gradient_aware_renderer(std::shared_ptr<Context> context);

namespace {

// One axis' density slices (and lighting terms when the TF shades).
struct DensityStack {
    StackGeometry g;
    std::vector<Texture> textures;
    bool lit = false;
    Vec3 light;
    int64_t bytes = 0;
};

// The pre-integration table for one segment length, as textures.
struct TableTextures {
    double delta = 0;
    int bins = 0;
    float density_lo = 0, density_hi = 1;  // the densities of the first and last bin
    Texture emission = Texture::create(), diffuse = Texture::create(), specular = Texture::create(),
            glossiness = Texture::create();
};

class PreintRenderer : public StackRenderer {
  public:
    explicit PreintRenderer(std::shared_ptr<Context> c)
        : StackRenderer(c), gradient_aware_(make_gradient_aware_renderer(c)) {
        context_->make_current();
        program_ = compile_fragment_program(shader_source::preint_frag, "preint.frag");
    }
    ~PreintRenderer() override {
        context_->make_current();
        clear();
        glDeleteProgram(program_);
    }
    std::string name() const override { return "texture-preint"; }

    Image render(const Scene& scene, const View& view, const RenderSettings& s,
                 RenderStats* stats) override {
        if (s.textures.gradient_aware) return gradient_aware_->render(scene, view, s, stats);
        return StackRenderer::render(scene, view, s, stats);
    }

  protected:
    void prepare(const Scene& scene, const Camera& camera, const RenderSettings& s, int axis,
                 RenderStats* stats) override {
        const StackGeometry g = stack_geometry(scene, axis, s.textures.size, s.textures.slices);
        // RGB16 (lit) or luminance16, three floats a texel to build.
        check_limits(g, 6, 3, stacks_[size_t(axis)] ? stacks_[size_t(axis)]->bytes : 0);
        const bool lit = scene.classification->needs_normals();
        const Vec3 light = camera.light();
        auto& st = stacks_[size_t(axis)];
        const bool same_light = !lit || !outside_tolerance(1, st ? st->light : light, 1, light,
                                                           true, s.textures.tolerance);
        if (!st || st->g.slices != g.slices || st->g.size_u != g.size_u || !same_light) {
            st = std::make_unique<DensityStack>();
            st->g = g;
            st->lit = lit;
            st->light = light;
            const int channels = lit ? 3 : 1;
            std::vector<float> texels(size_t(channels) * g.texels());
            for (int m = 0; m < g.slices; ++m) {
                sample_slice(scene, g, m, light, lit, texels.data());
                st->textures.push_back(Texture::create());
                upload_slice(st->textures.back().name(), g, lit ? GL_RGB16 : GL_LUMINANCE16,
                             lit ? GL_RGB : GL_LUMINANCE, texels.data());
            }
            check_gl("texture-preint slices");
            st->bytes = int64_t(g.slices) * int64_t(g.texels()) * (lit ? 6 : 2);
            stats->texture_bytes_built += st->bytes;
            stats->samples += int64_t(g.slices) * int64_t(g.texels());
        }
        // The table for the central ray's segment length, within the tolerance.
        const double delta = ray_slab_length(g, camera);
        auto& t = tables_[size_t(axis)];
        // Tolerance 0: built once, as the stacks (StackRenderer::outside_tolerance).
        if (!t ||
            (s.textures.tolerance > 0 && std::fabs(delta / t->delta - 1) > s.textures.tolerance)) {
            t = std::make_unique<TableTextures>();
            t->delta = delta;
            upload_table(*scene.classification, delta, t.get());
            stats->texture_bytes_built += int64_t(t->bins) * t->bins * 16 * 3;
        }
    }

    void draw(const Scene&, const Camera& camera, const RenderSettings&, int axis,
              RenderStats* stats) override {
        const DensityStack& st = *stacks_[size_t(axis)];
        const TableTextures& t = *tables_[size_t(axis)];
        const StackGeometry& g = st.g;
        glUseProgram(program_);
        const auto loc = [&](const char* n) { return glGetUniformLocation(program_, n); };
        glUniform1i(loc("front_slice"), 0);
        glUniform1i(loc("back_slice"), 1);
        glUniform1i(loc("table_emission"), 2);
        glUniform1i(loc("table_diffuse"), 3);
        glUniform1i(loc("table_specular"), 4);
        glUniform1i(loc("glossiness"), 5);
        const Vec3 eye = eye_position(camera);
        glUniform3f(loc("eye"), float(eye.x), float(eye.y), float(eye.z));
        glUniform3f(loc("forward"), float(camera.forward.x), float(camera.forward.y),
                    float(camera.forward.z));
        glUniform1f(loc("perspective"), camera.perspective ? 1.0f : 0.0f);
        const auto one_hot = [](int a) {
            return Vec3{a == 0 ? 1.0 : 0.0, a == 1 ? 1.0 : 0.0, a == 2 ? 1.0 : 0.0};
        };
        const Vec3 ax = one_hot(g.axis), au = one_hot(g.u), av = one_hot(g.v);
        glUniform3f(loc("axis"), float(ax.x), float(ax.y), float(ax.z));
        glUniform3f(loc("axis_u"), float(au.x), float(au.y), float(au.z));
        glUniform3f(loc("axis_v"), float(av.x), float(av.y), float(av.z));
        // texcoord(a, w) = w * (n - 1) / (extent n) + 0.5 / n.
        const auto scale = [&](int a, int n) {
            return g.extent[a] > 0 ? float((n - 1) / (g.extent[a] * n)) : 0.0f;
        };
        glUniform2f(loc("tex_scale"), scale(g.u, g.size_u), scale(g.v, g.size_v));
        glUniform2f(loc("tex_offset"), g.extent[g.u] > 0 ? 0.5f / float(g.size_u) : 0.5f,
                    g.extent[g.v] > 0 ? 0.5f / float(g.size_v) : 0.5f);
        glUniform1f(loc("slab"), float(g.slab()));
        glUniform1f(loc("delta0"), float(t.delta));
        glUniform1f(loc("bins"), float(t.bins));
        glUniform2f(loc("density_range"), t.density_lo, t.density_hi);
        glUniform1f(loc("lit"), st.lit ? 1.0f : 0.0f);
        const GLuint tables[4] = {t.emission.name(), t.diffuse.name(), t.specular.name(),
                                  t.glossiness.name()};
        for (int i = 0; i < 4; ++i) {
            glActiveTexture(GLenum(GL_TEXTURE2 + i));
            glBindTexture(GL_TEXTURE_2D, tables[i]);
        }
        // Slab between a slice and its neighbour farther from the eye, drawn at the front.
        const std::vector<int> order = back_to_front(g, camera);
        const Vec3 e = eye_position(camera);
        const double eye_axis = g.axis == 0 ? e.x : g.axis == 1 ? e.y : e.z;
        const double f_axis = g.axis == 0   ? camera.forward.x
                              : g.axis == 1 ? camera.forward.y
                                            : camera.forward.z;
        for (int m : order) {
            // The back neighbour lies away from the eye along the axis.
            const double dir =
                camera.perspective ? (g.position(m) >= eye_axis ? 1 : -1) : (f_axis > 0 ? 1 : -1);
            const int back = m + int(dir);
            if (back < 0 || back >= g.slices) continue;
            glActiveTexture(GL_TEXTURE0);
            glBindTexture(GL_TEXTURE_2D, st.textures[size_t(m)].name());
            glActiveTexture(GL_TEXTURE1);
            glBindTexture(GL_TEXTURE_2D, st.textures[size_t(back)].name());
            draw_slice_quad(g, m);
            ++stats->slices_drawn;
        }
        for (int i = 5; i >= 0; --i) {
            glActiveTexture(GLenum(GL_TEXTURE0 + i));
            glBindTexture(GL_TEXTURE_2D, 0);
        }
        glUseProgram(0);
    }

    int64_t bytes(int axis) const override {
        int64_t b = stacks_[size_t(axis)] ? stacks_[size_t(axis)]->bytes : 0;
        if (tables_[size_t(axis)])
            b += int64_t(tables_[size_t(axis)]->bins) * tables_[size_t(axis)]->bins * 16 * 3;
        return b;
    }
    void clear() override {
        for (auto& s : stacks_) s.reset();
        for (auto& t : tables_) t.reset();
    }

  private:
    static void upload_table(const Classification& c, double delta, TableTextures* t) {
        const PreIntegrationTable& table = c.preintegration(delta);
        const int n = table.bins();
        t->bins = n;
        t->density_lo = float(table.options().density_lo);
        t->density_hi = float(table.options().density_hi);
        std::vector<float> ea(size_t(4) * n * n), d(size_t(4) * n * n), sp(size_t(4) * n * n);
        for (int front = 0; front < n; ++front)
            for (int back = 0; back < n; ++back) {
                const PreIntegrated p = table.at(front, back);
                const size_t i = 4 * (size_t(front) * size_t(n) + size_t(back));
                ea[i] = p.emission.r, ea[i + 1] = p.emission.g, ea[i + 2] = p.emission.b;
                ea[i + 3] = p.alpha;
                d[i] = p.diffuse.r, d[i + 1] = p.diffuse.g, d[i + 2] = p.diffuse.b;
                sp[i] = p.specular.r, sp[i + 1] = p.specular.g, sp[i + 2] = p.specular.b;
            }
        std::vector<float> gloss(size_t(4) * n);
        for (int k = 0; k < n; ++k) gloss[size_t(4) * k] = table.profile().glossiness[size_t(k)];
        upload_float_texture(t->emission.name(), n, n, GL_RGBA32F, GL_RGBA, ea.data());
        upload_float_texture(t->diffuse.name(), n, n, GL_RGBA32F, GL_RGBA, d.data());
        upload_float_texture(t->specular.name(), n, n, GL_RGBA32F, GL_RGBA, sp.data());
        upload_float_texture(t->glossiness.name(), n, 1, GL_RGBA32F, GL_RGBA, gloss.data());
        check_gl("pre-integration table upload");
    }

    std::unique_ptr<Renderer> gradient_aware_;
    GLuint program_ = 0;
    std::array<std::unique_ptr<DensityStack>, 3> stacks_;
    std::array<std::unique_ptr<TableTextures>, 3> tables_;
};

}  // namespace

std::unique_ptr<Renderer> make_texture_preint_renderer(std::shared_ptr<Context> context) {
    return std::make_unique<PreintRenderer>(std::move(context));
}

}  // namespace vvis::gl
