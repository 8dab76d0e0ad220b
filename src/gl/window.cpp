#define GLFW_INCLUDE_NONE
#include "gl/window.h"

#include <GLFW/glfw3.h>

#include <cstdlib>
#include <mutex>

namespace vvis::gl {

namespace {
std::string g_glfw_error;
void on_error(int code, const char* text) {
    g_glfw_error = std::to_string(code) + ": " + (text ? text : "");
}

// glfwInit once per process; glfwTerminate at exit.
void init_glfw() {
    static std::once_flag once;
    static bool ok = false;
    std::call_once(once, [] {
        glfwSetErrorCallback(on_error);
        ok = glfwInit() == GLFW_TRUE;
        if (ok) std::atexit(glfwTerminate);
    });
    if (!ok)
        throw NoDisplay("GLFW: no display (" + g_glfw_error + "); set DISPLAY or use xvfb-run");
}
}  // namespace

std::unique_ptr<Window> Window::create(int width, int height, const std::string& title,
                                       bool visible) {
    const char* display = std::getenv("DISPLAY");
    const char* wayland = std::getenv("WAYLAND_DISPLAY");
    if ((!display || !*display) && (!wayland || !*wayland))
        throw NoDisplay("GLFW: no display (DISPLAY is not set); use xvfb-run");
    init_glfw();
    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
    glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
    GLFWwindow* w = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!w) throw NoDisplay("GLFW: glfwCreateWindow failed (" + g_glfw_error + ")");
    std::unique_ptr<Window> window(new Window(w));
    window->initialise("glfw");
    return window;
}

Window::Window(GLFWwindow* w) : window_(w) {}

Window::~Window() {
    if (glfwGetCurrentContext() == window_) glfwMakeContextCurrent(nullptr);
    glfwDestroyWindow(window_);
}

void* Window::proc_address(const char* name) const {
    return reinterpret_cast<void*>(glfwGetProcAddress(name));
}

void Window::bind() {
    glfwMakeContextCurrent(window_);
}

void Window::framebuffer_size(int* width, int* height) const {
    glfwGetFramebufferSize(window_, width, height);
}

void Window::swap_buffers() {
    glfwSwapBuffers(window_);
}

}  // namespace vvis::gl
