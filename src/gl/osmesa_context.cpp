// OSMesa (Mesa's off-screen renderer, llvmpipe): dlopen'ed with RTLD_LOCAL rather than
// linked, so plain gl* symbols never resolve into it, and a compatibility profile from
// OSMesaCreateContextAttribs (DESIGN.md section 5). Renderers draw into framebuffer objects;
// the OSMesa buffer itself is a small placeholder the context is made current with.
#include <dlfcn.h>

#include <stdexcept>
#include <vector>

#include "core/error.h"
#include "gl/gl.h"
#include "gl/platforms.h"

// Constants of the OSMesa API (Mesa's include/GL/osmesa.h).
namespace {
constexpr int kOsmesaFormat = 0x22, kOsmesaRgba = GL_RGBA, kOsmesaDepthBits = 0x30,
              kOsmesaProfile = 0x33, kOsmesaCompatProfile = 0x35, kOsmesaContextMajor = 0x36,
              kOsmesaContextMinor = 0x37;
using OsmContext = void*;
using CreateAttribs = OsmContext (*)(const int*, OsmContext);
using MakeCurrent = unsigned char (*)(OsmContext, void*, GLenum, GLsizei, GLsizei);
using Destroy = void (*)(OsmContext);
using GetProc = void* (*)(const char*);
}  // namespace

namespace vvis::gl {

namespace {

class OsmesaContext : public Context {
  public:
    OsmesaContext() {
        for (const char* name : {"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"}) {
            lib_ = dlopen(name, RTLD_NOW | RTLD_LOCAL);
            if (lib_) break;
        }
        if (!lib_)
            throw std::runtime_error("osmesa: libOSMesa is not installed (Debian: libosmesa6)");
        create_ = reinterpret_cast<CreateAttribs>(dlsym(lib_, "OSMesaCreateContextAttribs"));
        make_current_ = reinterpret_cast<MakeCurrent>(dlsym(lib_, "OSMesaMakeCurrent"));
        destroy_ = reinterpret_cast<Destroy>(dlsym(lib_, "OSMesaDestroyContext"));
        get_proc_ = reinterpret_cast<GetProc>(dlsym(lib_, "OSMesaGetProcAddress"));
        if (!create_ || !make_current_ || !destroy_ || !get_proc_)
            throw std::runtime_error("osmesa: libOSMesa lacks OSMesaCreateContextAttribs");
        const int attribs[] = {kOsmesaFormat,
                               kOsmesaRgba,
                               kOsmesaDepthBits,
                               0,
                               kOsmesaProfile,
                               kOsmesaCompatProfile,
                               kOsmesaContextMajor,
                               3,
                               kOsmesaContextMinor,
                               0,
                               0};
        context_ = create_(attribs, nullptr);
        if (!context_) {
            const int plain[] = {kOsmesaFormat, kOsmesaRgba, kOsmesaProfile, kOsmesaCompatProfile,
                                 0};
            context_ = create_(plain, nullptr);
        }
        if (!context_) throw std::runtime_error("osmesa: OSMesaCreateContextAttribs failed");
        initialise("osmesa");
    }
    ~OsmesaContext() override {
        if (context_) destroy_(context_);
        // libOSMesa stays loaded: unloading it under a live GLAD table would leave dangling
        // function pointers for anyone who still holds them.
    }
    void* proc_address(const char* name) const override { return get_proc_(name); }

  protected:
    void bind() override {
        if (!make_current_(context_, buffer_.data(), GL_UNSIGNED_BYTE, kSize, kSize))
            throw std::runtime_error("osmesa: OSMesaMakeCurrent failed");
    }

  private:
    static constexpr int kSize = 16;
    void* lib_ = nullptr;
    CreateAttribs create_ = nullptr;
    MakeCurrent make_current_ = nullptr;
    Destroy destroy_ = nullptr;
    GetProc get_proc_ = nullptr;
    OsmContext context_ = nullptr;
    std::vector<unsigned char> buffer_ = std::vector<unsigned char>(kSize * kSize * 4);
};

}  // namespace

std::unique_ptr<Context> make_osmesa_context() {
    return std::make_unique<OsmesaContext>();
}

std::unique_ptr<Context> create_headless_context(const std::string& backend, int device) {
    if (backend == "egl") return make_egl_context(EglPlatform::Auto, device);
    if (backend == "egl-surfaceless") return make_egl_context(EglPlatform::Surfaceless, device);
    if (backend == "egl-device") return make_egl_context(EglPlatform::Device, device);
    if (backend == "osmesa") return make_osmesa_context();
    std::string known;
    for (const std::string& b : headless_backends()) known += (known.empty() ? "" : ", ") + b;
    throw InputError("command line", "--backend",
                     "unknown GL back end '" + backend + "' (known: " + known + ")");
}

}  // namespace vvis::gl
