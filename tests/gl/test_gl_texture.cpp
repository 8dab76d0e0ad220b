// The GL texture renderers against the analytic slab, the CPU reference, each other and
// across back ends.
#include <cmath>
#include <cstdio>

#include "cpu/camera.h"
#include "gl/budget.h"
#include "gl/slices.h"
#include "gl_test_util.h"
#include "render_test_util.h"

namespace vvis::test {
namespace {

// Two overlapping emissive-absorptive bands: a semi-transparent scene that slicing shows.
TransferFunction bands_tf() {
    TransferFunction tf;
    tf.items.push_back(box_item(0.55, 0.75, {0.22, 0.12, 0.05}, 0.25));
    tf.items.push_back(box_item(0.30, 0.55, {0.004, 0.012, 0.03}, 0.04));
    return tf;
}

TEST(GlTexture, ConstantSlabTransmitsExpMinusTauL) {
    // 33 voxels deep along z, step-1 length 1: L = 32 world units.
    const Volume v = make_constant({16, 16, 33}, VoxelType::UInt8, 128);
    const double absorptivity = 0.05, emission = 0.4;
    TransferFunction tf;
    tf.items.push_back(box_item(0.0, 1.0, {emission, emission, emission}, absorptivity));
    const Scene scene = prepare_scene(v, tf);
    const double L = 32, tau = absorptivity;
    const double alpha = 1 - std::exp(-tau * L), color = emission * alpha / tau;
    for (const std::string name : {"texture", "texture-preint"}) {
        SCOPED_TRACE(name);
        RenderSettings s;
        s.textures.format = "rgba16f";  // 8-bit texels would round each slice's opacity
        const Image im =
            gl_renderer(name, "egl-surfaceless")->render(scene, square_view(32), s, nullptr);
        const float* p = im.pixel(16, 16);
        EXPECT_NEAR(p[3], alpha, 2e-3);
        EXPECT_NEAR(p[0], color, 2e-3 * color / alpha);
    }
}

struct Case {
    double azimuth, elevation;
};

// Stated tolerance: >= 30 dB at 48^3 with one slice per voxel, 96 x 96, bilinear slices
// against the trilinear reference (measured 32.0 dB along x, where a band edge runs across
// the slices, to 60.0 dB for texture-preint along z; two stacks gain ~1 dB at 30 degrees).
TEST(GlTexture, MatchesTheReferenceAtAxisAlignedAndObliqueViews) {
    const Volume v = make_marschner_lobb(48);
    const Scene scene = prepare_scene(v, bands_tf());
    for (const Case c : {Case{0, 0}, Case{30, 0}, Case{0, 30}, Case{90, 0}}) {
        const View view = square_view(96, c.azimuth, c.elevation);
        const Image ref = render_reference(scene, view);
        for (const std::string name : {"texture", "texture-preint"})
            for (int stacks : {1, 2}) {
                RenderSettings s;
                s.textures.stacks = stacks;
                const Image im =
                    gl_renderer(name, "egl-surfaceless")->render(scene, view, s, nullptr);
                const double p = psnr(im, ref);
                std::printf("%s, %d stack(s), azimuth %g, elevation %g: %.2f dB\n", name.c_str(),
                            stacks, c.azimuth, c.elevation, p);
                SCOPED_TRACE(name + " stacks " + std::to_string(stacks) + " azimuth " +
                             std::to_string(c.azimuth) + " elevation " +
                             std::to_string(c.elevation) + ": " + std::to_string(p) + " dB");
                EXPECT_GT(p, 30.0);
            }
    }
}

// 16-bit data whose values use 0..60 of 0..65535 (a haze at densities up to 0.0009) under a
// ramp from 0 at density 0 to 0.3 at 0.0087: the slices are classified through the material
// table and the slabs through the pre-integration table, both over the data's own density
// range (classify's DensityDomain; the shader gets it as density_range). Over [0, 1] every
// voxel fell into the first bin, transparent. Measured 59.0 dB (texture) and 58.6 dB
// (texture-preint) on llvmpipe.
TEST(GlTexture, LowRange16BitDataMatchesTheReference) {
    TfItem it;
    CurveItem c;
    c.points = {{0.0, {0.95f, 0.85f, 0.75f}, 0.0},
                {0.0087, {0.95f, 0.85f, 0.75f}, 0.3},
                {0.0287, {0.95f, 0.85f, 0.75f}, 0.0}};
    it.shape = c;
    TransferFunction tf;
    tf.items = {it};
    const Volume v = make_sphere({24, 24, 24}, VoxelType::UInt16, 8.0, 60, 0, 3.0);
    const Scene scene = prepare_scene(v, tf);
    const View view = square_view(48, 30, 20);
    const Image ref = render_reference(scene, view);
    for (const std::string name : {"texture", "texture-preint"}) {
        RenderSettings s;
        s.textures.format = "rgba16f";
        const Image im = gl_renderer(name, "egl-surfaceless")->render(scene, view, s, nullptr);
        const double p = psnr(im, ref);
        std::printf("%s, 16-bit 0..60: %.2f dB\n", name.c_str(), p);
        EXPECT_GT(p, 45.0) << name;
    }
}

TEST(GlTexture, EglAndOsmesaAgreeWithinOneLevel) {
    const Volume v = make_marschner_lobb(32);
    const Scene scene = prepare_scene(v, bands_tf());
    const View view = square_view(64, 30, 20);
    for (const std::string name : {"texture", "texture-preint"}) {
        SCOPED_TRACE(name);
        const Image a = gl_renderer(name, "egl-surfaceless")->render(scene, view, {}, nullptr);
        const Image b = gl_renderer(name, "osmesa")->render(scene, view, {}, nullptr);
        int worst = 0;
        for (size_t i = 0; i < a.rgba.size(); ++i)
            worst = std::max(
                worst, std::abs(int(quantize(a.rgba[i], 255)) - int(quantize(b.rgba[i], 255))));
        EXPECT_LE(worst, 1);
    }
}

TEST(GlTexture, ChoosesTheStackFacingTheView) {
    const Volume v = make_constant({20, 30, 10}, VoxelType::UInt8, 0, Spacing{1, 0.5, 2});
    const Scene scene = prepare_scene(v, bands_tf());
    int checked = 0;
    for (double el = -85; el <= 85; el += 17)
        for (double az = 0; az < 360; az += 13) {
            View view = square_view(16, az, el);
            const Camera cam = scene_camera(scene, view);
            const gl::StackChoice c = gl::choose_stacks(cam);
            const double f[3] = {std::fabs(cam.forward.x), std::fabs(cam.forward.y),
                                 std::fabs(cam.forward.z)};
            const int best = f[0] >= f[1] && f[0] >= f[2] ? 0 : (f[1] >= f[2] ? 1 : 2);
            EXPECT_EQ(c.order[0], best) << "azimuth " << az << " elevation " << el;
            EXPECT_GE(c.cosine[c.order[1]], c.cosine[c.order[2]]);
            ++checked;
        }
    EXPECT_GT(checked, 200);
    // Exactly along the axes.
    const auto first = [&](double az, double el) {
        return gl::choose_stacks(scene_camera(scene, square_view(8, az, el))).order[0];
    };
    EXPECT_EQ(first(0, 0), 2);
    EXPECT_EQ(first(90, 0), 0);
    EXPECT_EQ(first(0, 90), 1);
}

// A narrow band (Weiss & Westermann's hard case): slices alone miss most of it between
// slices, pre-integration catches it.
TEST(GlTexture, PreintegrationBeatsSlicesOnANarrowBandAtEqualSlices) {
    const Volume v = make_marschner_lobb(48);
    TransferFunction tf;
    tf.items.push_back(box_item(0.49, 0.51, {1.0, 0.8, 0.4}, 2.0));
    const Scene scene = prepare_scene(v, tf);
    const View view = square_view(96, 20, 10);
    const Image ref = render_reference(scene, view);
    RenderSettings s;
    s.textures.slices = 32;
    const double p_tex =
        psnr(gl_renderer("texture", "egl-surfaceless")->render(scene, view, s, nullptr), ref);
    const double p_pre = psnr(
        gl_renderer("texture-preint", "egl-surfaceless")->render(scene, view, s, nullptr), ref);
    std::printf("narrow band, 32 slices: texture %.2f dB, texture-preint %.2f dB\n", p_tex, p_pre);
    EXPECT_GT(p_pre, p_tex + 3) << "texture " << p_tex << " dB, texture-preint " << p_pre << " dB";
}

// The manual's example (5.1): 256 textures of 256 x 256 RGBA need 64 MiB per stack.
TEST(GlTexture, TextureMemoryIsCountedExactly) {
    const Volume v = make_constant({16, 16, 16}, VoxelType::UInt8, 0);
    const Scene scene = prepare_scene(v, bands_tf());
    RenderSettings s;
    s.textures.size = 256;
    s.textures.slices = 256;
    RenderStats st;
    gl_renderer("texture", "egl-surfaceless")->render(scene, square_view(8), s, &st);
    EXPECT_EQ(st.texture_bytes, int64_t(64) << 20);
    EXPECT_EQ(st.slices_drawn, 256);
    s.textures.format = "rgba4";
    gl_renderer("texture", "egl-surfaceless")->render(scene, square_view(8), s, &st);
    EXPECT_EQ(st.texture_bytes, int64_t(32) << 20);
    // The budget's arithmetic agrees.
    EXPECT_EQ(gl::plan_bytes(256, 256, 1, "rgba8", false), int64_t(64) << 20);
    EXPECT_EQ(gl::plan_bytes(256, 256, 3, "rgba8", false), int64_t(192) << 20);
    EXPECT_EQ(gl::plan_bytes(256, 256, 1, "rgba4", false), int64_t(32) << 20);
}

TEST(GlTexture, ReclassifiesOnlyBeyondTheTolerance) {
    const Volume v = make_marschner_lobb(24);
    const Scene scene = prepare_scene(v, bands_tf());
    std::unique_ptr<Renderer> r = gl_renderer("texture", "egl-surfaceless");
    RenderSettings s;
    RenderStats st;
    r->render(scene, square_view(32, 0), s, &st);
    EXPECT_GT(st.texture_bytes_built, 0);
    r->render(scene, square_view(32, 5), s, &st);  // 1/cos 5 deg = 1.0038: within 2 %
    EXPECT_EQ(st.texture_bytes_built, 0);
    r->render(scene, square_view(32, 30), s, &st);  // 1.155: rebuilt
    EXPECT_GT(st.texture_bytes_built, 0);
    s.textures.tolerance = 0;  // classify once
    r->render(scene, square_view(32, 0), s, &st);
    EXPECT_EQ(st.texture_bytes_built, 0);
}

TEST(GlTexture, GradientAwareSlabsRenderCloseToTheReference) {
    const Volume v = make_marschner_lobb(32);
    const Scene scene = prepare_scene(v, bands_tf());
    for (double az : {0.0, 180.0}) {  // both sides: slabs integrate towards the back
        const View view = square_view(64, az, 0);
        RenderSettings s;
        s.textures.gradient_aware = true;
        const Image im =
            gl_renderer("texture-preint", "egl-surfaceless")->render(scene, view, s, nullptr);
        EXPECT_GT(psnr(im, render_reference(scene, view)), 30.0) << "azimuth " << az;
    }
}

TEST(GlTexture, PerspectiveInsideAndOutsideRendersFinite) {
    const Volume v = make_marschner_lobb(24);
    const Scene scene = prepare_scene(v, bands_tf());
    for (double zoom : {1.0, 8.0}) {
        View view = square_view(48, 25, 15);
        view.perspective = true;
        view.zoom = zoom;
        for (const std::string name : {"texture", "texture-preint"}) {
            const Image im = gl_renderer(name, "egl-surfaceless")->render(scene, view, {}, nullptr);
            double sum = 0;
            for (float x : im.rgba) {
                ASSERT_TRUE(std::isfinite(x));
                sum += x;
            }
            EXPECT_GT(sum, 0) << name << " zoom " << zoom;
        }
    }
}

}  // namespace
}  // namespace vvis::test
