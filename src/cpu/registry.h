// The one registry of renderer names. CPU renderers are added by register_cpu_renderers(),
// GL renderers by src/gl at start-up; the CLI, the viewer, the tests and the benches all
// enumerate this list. An unknown name is an InputError listing the known ones.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cpu/renderer.h"

namespace vvis {

struct RendererInfo {
    std::string name;
    std::string description;
    std::string backend;  // "cpu" or "gl"
    std::function<std::unique_ptr<Renderer>()> create;
};

void register_renderer(RendererInfo info);  // replaces an entry of the same name
void register_cpu_renderers();              // idempotent
const std::vector<RendererInfo>& registered_renderers();
std::vector<std::string> renderer_names(const std::string& backend = "");
std::unique_ptr<Renderer> create_renderer(const std::string& name);

}  // namespace vvis
