// reference: the yardstick for every error figure (DESIGN.md section 6). The optical model
// of raycast-2 -- exact segment integration of the TF between samples, in double -- at a
// step of at most 1/64 voxel, with early termination only above 1 - 1e-6. With
// settings.analytic = "ml" or "sphere" it samples the continuous Marschner-Lobb or test
// sphere function (core/generators.h) at the grid's dimensions instead of the grid, with
// gradients by central differences of that function: the ground truth for reconstruction
// error. The analytic fields give density directly (matching uint8/uint16 grids made by
// make_marschner_lobb / make_test_sphere).
#pragma once

#include "cpu/renderer.h"

namespace vvis {

constexpr double kReferenceMaxStep = 1.0 / 64.0;
constexpr double kReferenceTermination = 1.0 - 1e-6;

class ReferenceRenderer : public Renderer {
  public:
    std::string name() const override { return "reference"; }
    Image render(const Scene& scene, const View& view, const RenderSettings& settings,
                 RenderStats* stats) override;
};

}  // namespace vvis
