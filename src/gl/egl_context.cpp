// EGL headless contexts (DESIGN.md section 5): the Mesa surfaceless platform or the device
// platform (EGL_EXT_platform_device, what NVIDIA machines offer), desktop OpenGL bound with
// eglBindAPI(EGL_OPENGL_API), no surface: the renderers draw into framebuffer objects.
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.h"
#include "gl/platforms.h"

namespace vvis::gl {

namespace {

template <class F>
F egl_proc(const char* name) {
    return reinterpret_cast<F>(eglGetProcAddress(name));
}

std::string egl_error(const char* what) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s failed (EGL error 0x%04x)", what, unsigned(eglGetError()));
    return buf;
}

std::vector<EGLDeviceEXT> query_devices() {
    const auto query = egl_proc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
    if (!query) return {};
    EGLint n = 0;
    if (!query(0, nullptr, &n) || n <= 0) return {};
    std::vector<EGLDeviceEXT> devices(static_cast<size_t>(n));
    if (!query(n, devices.data(), &n)) return {};
    devices.resize(size_t(n));
    return devices;
}

std::string device_extensions(EGLDeviceEXT device) {
    const auto query = egl_proc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
    const char* s = query ? query(device, EGL_EXTENSIONS) : nullptr;
    return s ? s : "";
}

bool is_software(EGLDeviceEXT device) {
    return device_extensions(device).find("EGL_MESA_device_software") != std::string::npos;
}

class EglContext : public Context {
  public:
    EglContext(EGLDisplay display, const std::string& backend) : display_(display) {
        EGLint major = 0, minor = 0;
        if (!eglInitialize(display_, &major, &minor))
            throw std::runtime_error(backend + ": " + egl_error("eglInitialize"));
        if (!eglBindAPI(EGL_OPENGL_API))
            throw std::runtime_error(backend + ": " + egl_error("eglBindAPI(EGL_OPENGL_API)"));
        // EGL_SURFACE_TYPE must be given: its default (window) matches no config headless.
        const EGLint config_attribs[] = {EGL_SURFACE_TYPE,
                                         EGL_PBUFFER_BIT,
                                         EGL_RENDERABLE_TYPE,
                                         EGL_OPENGL_BIT,
                                         EGL_RED_SIZE,
                                         8,
                                         EGL_GREEN_SIZE,
                                         8,
                                         EGL_BLUE_SIZE,
                                         8,
                                         EGL_ALPHA_SIZE,
                                         8,
                                         EGL_NONE};
        EGLConfig config = nullptr;
        EGLint count = 0;
        if (!eglChooseConfig(display_, config_attribs, &config, 1, &count) || count < 1) {
            const EGLint any[] = {EGL_SURFACE_TYPE, 0, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                  EGL_NONE};
            if (!eglChooseConfig(display_, any, &config, 1, &count) || count < 1)
                throw std::runtime_error(backend + ": no EGL config for desktop OpenGL");
        }
        const EGLint context_attribs[] = {EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                          EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT, EGL_NONE};
        context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, context_attribs);
        if (context_ == EGL_NO_CONTEXT)
            context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, nullptr);
        if (context_ == EGL_NO_CONTEXT)
            throw std::runtime_error(backend + ": " + egl_error("eglCreateContext"));
        initialise(backend);
    }
    ~EglContext() override {
        eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
        // The display stays initialised: terminating it would destroy other contexts on
        // the same display (EGL displays are per platform and device, shared).
    }
    void* proc_address(const char* name) const override {
        return reinterpret_cast<void*>(eglGetProcAddress(name));
    }

  protected:
    void bind() override {
        if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
            throw std::runtime_error(egl_error("eglMakeCurrent (surfaceless)"));
    }

  private:
    EGLDisplay display_;
    EGLContext context_ = EGL_NO_CONTEXT;
};

EGLDisplay platform_display(EGLenum platform, void* native) {
    const auto get = egl_proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
    if (!get) throw std::runtime_error("EGL: eglGetPlatformDisplayEXT is missing");
    return get(platform, native, nullptr);
}

std::unique_ptr<Context> surfaceless() {
    const EGLDisplay d = platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY);
    if (d == EGL_NO_DISPLAY)
        throw std::runtime_error("egl-surfaceless: the Mesa surfaceless platform is missing");
    return std::make_unique<EglContext>(d, "egl-surfaceless");
}

std::unique_ptr<Context> device(const std::vector<EGLDeviceEXT>& devices, int index) {
    if (devices.empty())
        throw InputError("command line", "--backend",
                         "egl-device: this machine has no EGL devices (eglQueryDevicesEXT); use "
                         "egl-surfaceless or osmesa");
    if (index < 0 || size_t(index) >= devices.size())
        throw InputError("command line", "--device",
                         "egl-device: device " + std::to_string(index) + " of " +
                             std::to_string(devices.size()) +
                             " does not exist (the devices are 0.." +
                             std::to_string(devices.size() - 1) + ")");
    const EGLDisplay d = platform_display(EGL_PLATFORM_DEVICE_EXT, devices[size_t(index)]);
    if (d == EGL_NO_DISPLAY) throw std::runtime_error("egl-device: no display for the device");
    return std::make_unique<EglContext>(d, "egl-device");
}

}  // namespace

std::vector<std::string> egl_devices() {
    std::vector<std::string> out;
    const std::vector<EGLDeviceEXT> devices = query_devices();
    for (size_t i = 0; i < devices.size(); ++i)
        out.push_back(std::to_string(i) + (is_software(devices[i]) ? ": software" : ": hardware") +
                      " (" + device_extensions(devices[i]) + ")");
    return out;
}

std::unique_ptr<Context> make_egl_context(EglPlatform platform, int index) {
    const std::vector<EGLDeviceEXT> devices = query_devices();
    if (platform == EglPlatform::Device) return device(devices, index < 0 ? 0 : index);
    if (platform == EglPlatform::Surfaceless) return surfaceless();
    // Auto: a hardware device first (a GPU machine), then surfaceless, then any device.
    if (index >= 0) return device(devices, index);
    for (size_t i = 0; i < devices.size(); ++i) {
        if (is_software(devices[i])) continue;
        try {
            return device(devices, int(i));
        } catch (const std::runtime_error&) {
        }
    }
    try {
        return surfaceless();
    } catch (const std::runtime_error& e) {
        if (devices.empty()) throw;
        return device(devices, 0);
    }
}

}  // namespace vvis::gl
