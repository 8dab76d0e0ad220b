// Projections along the ray (tutorial seeds/002): maximum (mip), minimum (minip) and
// average (xray) intensity, first hit above a threshold (first-hit, closest vessel
// projection, coloured by the TF), and the first crossing of an isovalue refined by
// bisection and Phong shaded (iso).
#pragma once

#include "cpu/camera.h"
#include "cpu/renderer.h"

namespace vvis {

class ProjectionRenderer : public Renderer {
  public:
    enum class Mode { Maximum, Minimum, Average, FirstHit, Iso };
    explicit ProjectionRenderer(Mode mode) : mode_(mode) {}
    std::string name() const override;
    bool needs_gradients() const override { return mode_ == Mode::FirstHit || mode_ == Mode::Iso; }
    // Only first-hit colours its hits from the TF.
    bool uses_transfer_function() const override { return mode_ == Mode::FirstHit; }
    Image render(const Scene& scene, const View& view, const RenderSettings& settings,
                 RenderStats* stats) override;

  private:
    Mode mode_;
};

// The iso renderer's hit search, exposed for tests: the first t along origin + t*dir (world
// units, inside the clipped range) where the reconstructed density crosses `isovalue`
// upwards or downwards between samples `step` apart, refined by bisection until the
// bracket is below 1e-4 voxel. False when there is no crossing.
bool find_isosurface(const Scene& scene, const RenderSettings& settings, const Vec3& origin,
                     const Vec3& dir, double t0, double t1, double step, double* t_hit);

}  // namespace vvis
