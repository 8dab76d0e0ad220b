// raycast-1, raycast-2 and raycast-preint (see composite.cpp).
#pragma once

#include "cpu/renderer.h"

namespace vvis {

class CompositeRenderer : public Renderer {
  public:
    enum class Mode { Sample, Segment, PreIntegrated };
    explicit CompositeRenderer(Mode mode) : mode_(mode) {}
    std::string name() const override;
    Image render(const Scene& scene, const View& view, const RenderSettings& settings,
                 RenderStats* stats) override;

  private:
    Mode mode_;
};

}  // namespace vvis
