#include "cpu/registry.h"

#include <algorithm>
#include <mutex>

#include "core/error.h"
#include "cpu/composite.h"
#include "cpu/projection.h"
#include "cpu/reference.h"
#include "cpu/shearwarp.h"

namespace vvis {

namespace {
std::vector<RendererInfo>& entries() {
    static std::vector<RendererInfo> list;
    return list;
}
std::mutex& registry_mutex() {
    static std::mutex m;
    return m;
}
}  // namespace

void register_renderer(RendererInfo info) {
    std::lock_guard<std::mutex> lock(registry_mutex());
    auto& list = entries();
    for (RendererInfo& e : list) {
        if (e.name == info.name) {
            e = std::move(info);
            return;
        }
    }
    list.push_back(std::move(info));
}

void register_cpu_renderers() {
    using C = CompositeRenderer;
    using P = ProjectionRenderer;
    const auto composite = [](C::Mode m) {
        return [m] { return std::unique_ptr<Renderer>(new C(m)); };
    };
    const auto projection = [](P::Mode m) {
        return [m] { return std::unique_ptr<Renderer>(new P(m)); };
    };
    register_renderer({"raycast-1", "sample, classify, shade, composite (vvis Raycasting 1)", "cpu",
                       composite(C::Mode::Sample)});
    register_renderer({"raycast-2",
                       "exact segment integration of the 2D TF between samples (vvis "
                       "Raycasting 2, made exact)",
                       "cpu", composite(C::Mode::Segment)});
    register_renderer({"raycast-preint",
                       "pre-integration table per segment (1D TF, gradient ranges ignored)", "cpu",
                       composite(C::Mode::PreIntegrated)});
    register_renderer({"mip", "maximum intensity projection", "cpu", projection(P::Mode::Maximum)});
    register_renderer(
        {"minip", "minimum intensity projection", "cpu", projection(P::Mode::Minimum)});
    register_renderer(
        {"xray", "average density along the ray", "cpu", projection(P::Mode::Average)});
    register_renderer({"first-hit",
                       "first sample above --threshold, in its TF colour (closest vessel "
                       "projection)",
                       "cpu", projection(P::Mode::FirstHit)});
    register_renderer({"iso", "first crossing of --isovalue, bisection-refined, Phong shaded",
                       "cpu", projection(P::Mode::Iso)});
    register_renderer({"reference",
                       "exact segment integration at step <= 1/64 in double: the yardstick", "cpu",
                       [] { return std::unique_ptr<Renderer>(new ReferenceRenderer()); }});
    register_renderer({"shearwarp",
                       "shear-warp (Lacroute & Levoy 1994): run-length encoded slices, "
                       "bilinear, early termination, warp",
                       "cpu", [] { return std::unique_ptr<Renderer>(new ShearWarpRenderer()); }});
}

const std::vector<RendererInfo>& registered_renderers() {
    return entries();
}

std::vector<std::string> renderer_names(const std::string& backend) {
    std::lock_guard<std::mutex> lock(registry_mutex());
    std::vector<std::string> names;
    for (const RendererInfo& e : entries())
        if (backend.empty() || e.backend == backend) names.push_back(e.name);
    return names;
}

std::unique_ptr<Renderer> create_renderer(const std::string& name) {
    std::function<std::unique_ptr<Renderer>()> create;
    {
        std::lock_guard<std::mutex> lock(registry_mutex());
        for (const RendererInfo& e : entries())
            if (e.name == name) create = e.create;
    }
    if (!create) {
        std::string known;
        for (const std::string& n : renderer_names()) known += (known.empty() ? "" : ", ") + n;
        throw InputError("command line", "--renderer",
                         "unknown renderer '" + name + "'; known: " + known);
    }
    return create();
}

}  // namespace vvis
