#include "gl/context.h"

#include <mutex>
#include <stdexcept>

#include "gl/gl.h"

namespace vvis::gl {

namespace {
const Context* g_loaded = nullptr;  // the context GLAD's pointers belong to
Context* g_loading = nullptr;

GLADapiproc load_proc(const char* name) {
    return reinterpret_cast<GLADapiproc>(g_loading->proc_address(name));
}

std::mutex g_shared_mutex;
std::shared_ptr<Context> g_shared;
std::string g_backend = "egl";
int g_device = -1;

// GL_NVX_gpu_memory_info and GL_ATI_meminfo enums (their extension specifications).
constexpr GLenum kNvxTotal = 0x9048, kNvxAvailable = 0x9049, kAtiTextureFree = 0x87FC;
}  // namespace

void check_gl(const char* what) {
    const GLenum e = glGetError();
    if (e != GL_NO_ERROR) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "0x%04x", unsigned(e));
        throw std::runtime_error(std::string("GL error ") + buf + " in " + what);
    }
}

Context::~Context() {
    if (g_loaded == this) g_loaded = nullptr;
}

void Context::make_current() {
    bind();
    if (g_loaded != this) {
        g_loading = this;
        const int version = gladLoadGL(load_proc);
        g_loading = nullptr;
        if (version == 0) throw std::runtime_error("GLAD could not load GL for " + info_.backend);
        g_loaded = this;
    }
}

void Context::initialise(const std::string& backend) {
    info_.backend = backend;
    g_loaded = nullptr;
    make_current();
    const auto str = [](GLenum e) {
        const GLubyte* s = glGetString(e);
        return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
    };
    info_.vendor = str(GL_VENDOR);
    info_.renderer = str(GL_RENDERER);
    info_.version = str(GL_VERSION);
    if (!GLAD_GL_VERSION_2_1)
        throw std::runtime_error(backend + ": GL 2.1 or later needed, got " + info_.version);
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &info_.max_texture_size);
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &info_.max_3d_texture_size);
    if (GLAD_GL_NVX_gpu_memory_info) {
        GLint total = 0, available = 0;
        glGetIntegerv(kNvxTotal, &total);
        glGetIntegerv(kNvxAvailable, &available);
        info_.total_memory_kib = total;
        info_.available_memory_kib = available;
    } else if (GLAD_GL_ATI_meminfo) {
        GLint free_kib[4] = {0, 0, 0, 0};
        glGetIntegerv(kAtiTextureFree, free_kib);
        info_.available_memory_kib = free_kib[0];
    }
    glGetError();  // clear anything the queries raised
}

const std::vector<std::string>& headless_backends() {
    static const std::vector<std::string> names = {"egl", "egl-surfaceless", "egl-device",
                                                   "osmesa"};
    return names;
}

void set_default_backend(const std::string& backend, int device) {
    std::lock_guard<std::mutex> lock(g_shared_mutex);
    if (g_shared && (backend != g_backend || device != g_device)) g_shared.reset();
    g_backend = backend;
    g_device = device;
}

std::shared_ptr<Context> shared_context() {
    std::lock_guard<std::mutex> lock(g_shared_mutex);
    if (!g_shared) g_shared = create_headless_context(g_backend, g_device);
    return g_shared;
}

void set_shared_context(std::shared_ptr<Context> context) {
    std::lock_guard<std::mutex> lock(g_shared_mutex);
    g_shared = std::move(context);
}

}  // namespace vvis::gl
