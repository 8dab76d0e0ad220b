// GL contexts and image upload: EGL (surfaceless, auto), OSMesa, GLFW under a display.
#include <cstdlib>
#include <random>

#include "gl/draw.h"
#include "gl/window.h"
#include "gl_test_util.h"

namespace vvis::test {
namespace {

TEST(GlContext, HeadlessBackendsCreateCompatibilityContexts) {
    for (const std::string b : {"egl-surfaceless", "osmesa", "egl"}) {
        SCOPED_TRACE(b);
        std::shared_ptr<gl::Context> c = context_for(b);
        ASSERT_TRUE(c);
        c->make_current();
        EXPECT_FALSE(c->info().renderer.empty());
        EXPECT_FALSE(c->info().version.empty());
        EXPECT_GE(c->info().max_texture_size, 2048);
        EXPECT_TRUE(GLAD_GL_VERSION_2_1);
    }
}

TEST(GlContext, UnknownBackendIsRefusedWithTheList) {
    try {
        gl::create_headless_context("vulkan");
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("vulkan"), std::string::npos) << what;
        EXPECT_NE(what.find("osmesa"), std::string::npos) << what;
    }
}

// Switching between contexts reloads GL: each draws into its own framebuffer.
TEST(GlContext, SwitchingContextsKeepsEachUsable) {
    for (int round = 0; round < 2; ++round)
        for (const std::string b : {"egl-surfaceless", "osmesa"}) {
            SCOPED_TRACE(b);
            context_for(b)->make_current();
            gl::Framebuffer fb(4, 3);
            fb.bind();
            glClearColor(0.25f, 0.5f, 0.75f, 1.0f);
            glClear(GL_COLOR_BUFFER_BIT);
            const Image im = fb.read();
            EXPECT_FLOAT_EQ(im.pixel(3, 2)[0], 0.25f);
            EXPECT_FLOAT_EQ(im.pixel(0, 0)[2], 0.75f);
            glBindFramebuffer(GL_FRAMEBUFFER, 0);
        }
}

// A CPU image uploaded as a texture, drawn and read back is the same at 8 bits.
TEST(GlUpload, EightBitImagesRoundTripLosslessly) {
    std::mt19937 rng(7);
    Image im(37, 23);
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x) {
            const int a = int(rng() % 256);
            const auto c = [&] { return a == 0 ? 0 : int(rng() % unsigned(a + 1)); };
            im.set(x, y, c() / 255.0f, c() / 255.0f, c() / 255.0f, a / 255.0f);
        }
    for (const std::string b : {"egl-surfaceless", "osmesa"}) {
        SCOPED_TRACE(b);
        context_for(b)->make_current();
        gl::Framebuffer fb(im.width, im.height);
        fb.bind();
        glClearColor(0, 0, 0, 0);
        glClear(GL_COLOR_BUFFER_BIT);
        const gl::Texture t = gl::upload_image(im);
        gl::draw_fullscreen(t.name());
        const Image back = fb.read();
        int differences = 0;
        for (size_t i = 0; i < im.rgba.size(); ++i)
            differences += quantize(back.rgba[i], 255) != quantize(im.rgba[i], 255);
        EXPECT_EQ(differences, 0);
        // Row 0 is the top in both.
        EXPECT_EQ(quantize(back.pixel(5, 0)[3], 255), quantize(im.pixel(5, 0)[3], 255));
    }
}

TEST(GlWindow, GlfwWindowDrawsOrSkipsWithoutADisplay) {
    const char* display = std::getenv("DISPLAY");
    if (!display || !*display) GTEST_SKIP() << "no DISPLAY (scripts/test runs this under xvfb-run)";
    std::unique_ptr<gl::Window> w;
    try {
        w = gl::Window::create(64, 48, "vvis test", false);
    } catch (const gl::NoDisplay& e) {
        GTEST_SKIP() << e.what();
    }
    w->make_current();
    EXPECT_EQ(w->info().backend, "glfw");
    gl::Framebuffer fb(8, 8);
    fb.bind();
    glClearColor(1, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    EXPECT_FLOAT_EQ(fb.read().pixel(2, 2)[0], 1.0f);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    // And the window's own framebuffer.
    glViewport(0, 0, 64, 48);
    glClearColor(0, 1, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    unsigned char px[4] = {0, 0, 0, 0};
    glReadPixels(10, 10, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, px);
    EXPECT_EQ(px[1], 255);
    w->swap_buffers();
}

TEST(GlWindow, NoDisplayIsAClearError) {
    const char* saved = std::getenv("DISPLAY");
    const std::string keep = saved ? saved : "";
    ::unsetenv("DISPLAY");
    const char* wayland = std::getenv("WAYLAND_DISPLAY");
    if (wayland && *wayland) GTEST_SKIP() << "a Wayland display is set";
    EXPECT_THROW(gl::Window::create(16, 16, "x", false), gl::NoDisplay);
    if (saved) ::setenv("DISPLAY", keep.c_str(), 1);
}

}  // namespace
}  // namespace vvis::test
