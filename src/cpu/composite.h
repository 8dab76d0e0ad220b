// raycast-1, raycast-2 and raycast-preint (see composite.cpp).
#pragma once

#include <memory>

#include "cpu/renderer.h"

namespace vvis {

class CompositeRenderer : public Renderer {
  public:
    enum class Mode { Sample, Segment, PreIntegrated };
    explicit CompositeRenderer(Mode mode);
    std::string name() const override;
    Image render(const Scene& scene, const View& view, const RenderSettings& settings,
                 RenderStats* stats) override;

    // raycast-1's cell mask (trilinear_grid.h) for the scene of the last frames.
    struct MaskCache;

  private:
    Mode mode_;
    std::shared_ptr<MaskCache> mask_cache_;
};

}  // namespace vvis
