// GL contexts (DESIGN.md section 5): EGL headless (surfaceless or device platform), OSMesa
// and a GLFW window behind one small interface. GLAD's function pointers are global, so
// make_current() reloads them with the context's own getproc whenever the current context
// changes; every GL renderer calls it before drawing.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace vvis::gl {

struct ContextInfo {
    std::string backend;  // "egl-surfaceless", "egl-device", "osmesa", "glfw"
    std::string vendor, renderer, version;
    int max_texture_size = 0, max_3d_texture_size = 0;
    // Dedicated / available video memory in KiB where the driver says
    // (GL_NVX_gpu_memory_info, GL_ATI_meminfo); 0 when unknown.
    long long total_memory_kib = 0, available_memory_kib = 0;
};

class Context {
  public:
    virtual ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    // Makes this context current on the calling thread and (re)loads GL for it.
    void make_current();
    const ContextInfo& info() const { return info_; }
    // The context's getproc, for loaders.
    virtual void* proc_address(const char* name) const = 0;

  protected:
    Context() = default;
    virtual void bind() = 0;  // the platform's make-current
    // Called by implementations once their context exists: loads GL, fills info().
    void initialise(const std::string& backend);

  private:
    ContextInfo info_;
};

// A headless context. backend: "egl" (a hardware EGL device if there is one, else the
// surfaceless platform, else any device), "egl-surfaceless", "egl-device" (device by
// index, -1 = first), "osmesa". Throws std::runtime_error with the reason when the
// platform is missing.
std::unique_ptr<Context> create_headless_context(const std::string& backend, int device = -1);
const std::vector<std::string>& headless_backends();

// EGL devices the device platform lists: "index: name (extensions)".
std::vector<std::string> egl_devices();

// The process-wide context that GL renderers created from the registry draw with: set by
// the viewer (its window) or created headless on first use with the default backend.
void set_default_backend(const std::string& backend, int device = -1);
std::shared_ptr<Context> shared_context();
void set_shared_context(std::shared_ptr<Context> context);

}  // namespace vvis::gl
