// The compositing ray casters: raycast-1 (sample, classify, shade, composite: vvis
// Raycasting 1), raycast-2 (exact segment integration from classify: vvis Raycasting 2, made
// exact) and raycast-preint (pre-integration table per segment). Front to back with
// premultiplied colour; early termination at the settings' threshold.
#include "cpu/composite.h"

#include <mutex>

#include "cpu/composite_fn.h"
#include "cpu/point_caster.h"

namespace vvis {

struct CompositeRenderer::MaskCache {
    std::mutex mutex;
    const Volume* volume = nullptr;
    std::weak_ptr<const Classification> classification;
    std::weak_ptr<const BrickGrid> bricks;
    float threshold = 0;
    std::shared_ptr<const CellMask> mask;
};

CompositeRenderer::CompositeRenderer(Mode mode)
    : mode_(mode), mask_cache_(std::make_shared<MaskCache>()) {}

namespace {

template <class Fn, class Make>
Image cast(const RayFrame& frame, const View& view, const RenderSettings& settings, Make make,
           RenderStats* stats) {
    return visit_voxels(*frame.scene->volume, [&](const auto* voxels) {
        using T = std::remove_cv_t<std::remove_pointer_t<decltype(voxels)>>;
        const GridSampler<T> sampler(*frame.scene->volume, frame.scene->gradients.get());
        return cast_rays<Fn>(frame, view, settings.empty_space_skipping, sampler, make, stats);
    });
}

// raycast-1 with trilinear reconstruction: the point-sampling fast path (point_caster.h).
// The cell mask is built on the first frame of a scene and kept; its time (mask_ms) is
// setup.
Image cast_raycast1_linear(const RayFrame& frame, const View& view, const Common& c,
                           CompositeRenderer::MaskCache& cache, RenderStats* stats,
                           double* mask_ms) {
    const Scene& scene = *frame.scene;
    const MaterialTable& table = scene.classification->materials();
    const std::vector<BinOptics> bins = bin_optics(table, frame.step);
    return visit_voxels(*scene.volume, [&](const auto* voxels) {
        using T = std::remove_cv_t<std::remove_pointer_t<decltype(voxels)>>;
        const TrilinearGrid<T> grid(*scene.volume, scene.gradients.get());
        const float reject = raycast1_reject(table, bins, grid);
        std::shared_ptr<const CellMask> mask;
        if (frame.settings->empty_space_skipping && std::isfinite(reject)) {
            const StatsTimer timer;
            std::lock_guard<std::mutex> lock(cache.mutex);
            if (cache.volume != scene.volume ||
                cache.classification.lock() != scene.classification ||
                cache.bricks.lock() != scene.bricks || cache.threshold != reject || !cache.mask) {
                cache.mask = std::make_shared<const CellMask>(grid.cell_mask(reject));
                cache.volume = scene.volume;
                cache.classification = scene.classification;
                cache.bricks = scene.bricks;
                cache.threshold = reject;
            }
            mask = cache.mask;
            *mask_ms = timer.ms();
        }
        return cast_point_rays<T, Raycast1Point<T>>(
            frame, view, frame.settings->empty_space_skipping, grid, mask.get(),
            [&] { return Raycast1Point<T>(c, grid, bins.data(), reject); }, stats);
    });
}

}  // namespace

Image CompositeRenderer::render(const Scene& scene, const View& view,
                                const RenderSettings& settings, RenderStats* stats) {
    FrameScope frame_scope(name(), settings, view, stats);
    RenderStats& st = frame_scope.stats();
    const double step = step_length(scene, settings);
    const RayFrame frame = make_frame(scene, view, settings, step);
    st.setup_ms = frame_scope.elapsed_ms();
    Image image;
    const StatsTimer rays;
    double mask_ms = 0;
    if (mode_ == Mode::Sample) {
        const Common c = common(frame, scene.brick_visible.data());
        if (settings.interpolation == Interpolation::Linear)
            image = cast_raycast1_linear(frame, view, c, *mask_cache_, &st, &mask_ms);
        else
            image = cast<Raycast1>(
                frame, view, settings, [&] { return Raycast1(c); }, &st);
    } else if (mode_ == Mode::Segment) {
        const Common c = common(frame, scene.brick_visible.data());
        image = cast<Raycast2>(
            frame, view, settings, [&] { return Raycast2(c); }, &st);
    } else {
        const StatsTimer classify;
        const PreIntegrationTable& table = scene.classification->preintegration(
            step, 0,
            settings.preint_mean_value ? PreIntegrationColor::MeanValue
                                       : PreIntegrationColor::Attenuated);
        // The table ignores gradient ranges, so a brick may only be skipped when nothing at
        // any gradient length is visible in its density range.
        const Visibility& vis = scene.classification->visibility();
        std::vector<uint8_t> visible(scene.brick_visible.size());
        for (size_t b = 0; b < visible.size(); ++b) {
            const BrickRange& r = scene.bricks->brick(int64_t(b));
            visible[b] = vis.any_visible(r.density_min, r.density_max, 0.0f, 1.0f);
        }
        st.classify_ms = classify.ms();
        const Common c = common(frame, visible.data());
        const bool lit = scene.classification->needs_normals() && scene.gradients;
        image = cast<RaycastPreint>(
            frame, view, settings, [&] { return RaycastPreint(c, &table, lit); }, &st);
    }
    st.setup_ms += mask_ms;
    st.render_ms = rays.ms() - st.classify_ms - mask_ms;
    return frame_scope.finish(std::move(image));
}

std::string CompositeRenderer::name() const {
    switch (mode_) {
        case Mode::Sample:
            return "raycast-1";
        case Mode::Segment:
            return "raycast-2";
        case Mode::PreIntegrated:
            break;
    }
    return "raycast-preint";
}

}  // namespace vvis
