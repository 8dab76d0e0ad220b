#include "cpu/reference.h"

#include "core/generators.h"
#include "cpu/composite_fn.h"

namespace vvis {

namespace {

class AnalyticSampler {
  public:
    AnalyticSampler(const std::string& field, const Dims& dims, const Spacing& spacing)
        : ml_(field == "ml"), dims_(dims), spacing_(spacing) {}

    double value(double x, double y, double z) const {
        if (ml_) {
            const auto unit = [](double v, int64_t n) { return -1.0 + 2.0 * v / double(n - 1); };
            return marschner_lobb(unit(x, dims_.x), unit(y, dims_.y), unit(z, dims_.z));
        }
        return test_sphere(dims_.x, x, y, z);
    }

    GridSample sample(Interpolation, double x, double y, double z, bool with_gradient) const {
        GridSample s;
        s.density = float(value(x, y, z));
        if (with_gradient) {
            // Central differences of the continuous field, h = 1e-3 voxel, in world units.
            const double h = 1e-3;
            const double gx = (value(x + h, y, z) - value(x - h, y, z)) / (2 * h * spacing_.x);
            const double gy = (value(x, y + h, z) - value(x, y - h, z)) / (2 * h * spacing_.y);
            const double gz = (value(x, y, z + h) - value(x, y, z - h)) / (2 * h * spacing_.z);
            s.gradient = {float(gx), float(gy), float(gz)};
            s.gradient_length = float(std::sqrt(gx * gx + gy * gy + gz * gz));
            s.has_gradient = true;
        }
        s.x = x, s.y = y, s.z = z;
        return s;
    }

    void add_gradient(Interpolation interp, GridSample& s) const {
        if (!s.has_gradient) s = sample(interp, s.x, s.y, s.z, true);
    }

  private:
    bool ml_;
    Dims dims_;
    Spacing spacing_;
};

}  // namespace

Image ReferenceRenderer::render(const Scene& scene, const View& view,
                                const RenderSettings& settings, RenderStats* stats) {
    FrameScope frame_scope(name(), settings, view, stats);
    RenderStats& st = frame_scope.stats();
    RenderSettings s = settings;
    // At most 1/64 of the finest voxel spacing (the step is in units of the X spacing).
    const Spacing sp = scene.volume->spacing();
    s.step = std::min(settings.step, kReferenceMaxStep * std::min({sp.x, sp.y, sp.z}) / sp.x);
    s.termination_threshold = kReferenceTermination;
    const RayFrame frame = make_frame(scene, view, s, step_length(scene, s));
    st.setup_ms = frame_scope.elapsed_ms();
    const StatsTimer rays;
    const Common c = common(frame, scene.brick_visible.data());
    Image image;
    if (!s.analytic.empty()) {
        const AnalyticSampler sampler(s.analytic, scene.volume->dims(), scene.volume->spacing());
        // The bricks describe the grid, not the continuous field: no skipping.
        image = cast_rays<Raycast2>(
            frame, view, false, sampler, [&] { return Raycast2(c); }, &st);
    } else {
        image = visit_voxels(*scene.volume, [&](const auto* voxels) {
            using T = std::remove_cv_t<std::remove_pointer_t<decltype(voxels)>>;
            const GridSampler<T> sampler(*scene.volume, scene.gradients.get());
            return cast_rays<Raycast2>(
                frame, view, s.empty_space_skipping, sampler, [&] { return Raycast2(c); }, &st);
        });
    }
    st.render_ms = rays.ms();
    return frame_scope.finish(std::move(image));
}

}  // namespace vvis
