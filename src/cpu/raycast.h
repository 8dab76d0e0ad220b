// The ray-casting scaffold every CPU ray caster shares: tiles on oneTBB threads, the
// camera, box clipping, sample positions, empty-space skipping over the min-max bricks and
// early ray termination. A renderer supplies a RayFunction (what to do with the samples);
// the scaffold supplies where the samples are.
//
// Sample positions along a ray clipped to the box of voxel centres [t0, t1]:
// t_k = t0 + k * step for k = 0..floor((t1 - t0)/step), then t1 itself when the last t_k
// falls short of it, so segments between consecutive positions tile [t0, t1] exactly.
// Skipping: before sampling a position the scaffold looks at the brick that holds it; if
// the ray function calls the brick irrelevant (for composite renderers: nothing in it can
// be visible), it jumps to the first position past the brick and resumes one position
// earlier, so the segment that enters the next brick is still integrated from its true
// front sample. Where the first position past the brick lies in an irrelevant brick that
// shares a face with it, the segment between them lies in the two (their union is a box)
// and adds nothing, so the jump goes on from that brick: a run of empty bricks costs two
// samples, not two per brick (the 512^3 sphere under a lit ramp, raycast-2 looking along
// -z: 16.6 M samples, the same view from the other side 9.5 M, as positions on a brick's
// lower face belong to that brick). Positions never move, so skipping changes the work, not
// the image.
//
// Samples arrive without their gradient; a ray function that needs one (a visible sample
// that is shaded, a visible segment) asks for it through the `gradient` callable, so empty
// and transparent stretches cost a density lookup only.
//
// A RayFunction has:
//   void begin();                                  a new ray
//   bool relevant(int64_t brick) const;            may the scaffold skip this brick?
//   template <class G> bool visit(GridSample& s, double t, double to_next, const G& gradient);
//                                                  false: stop the ray; gradient(sample) fills
//                                                  in a sample's gradient
//   void gap();                                    the samples after the last one visited are
//                                                  skipped: do not join a segment across them
//   bool terminated() const;                       stopped by early termination?
//   void finish(float rgba[4]) const;              the pixel (premultiplied)
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cmath>

#include "cpu/camera.h"
#include "cpu/sampler.h"

namespace vvis {

struct RayFrame {
    const Scene* scene = nullptr;
    const RenderSettings* settings = nullptr;
    Camera camera;
    double step = 1;  // world units between samples
    double spacing[3] = {1, 1, 1};
    double inv_gradient_max = 0;  // normalises gradient length for the TF axis
    Vec3 light, half;             // unit vectors, towards the light
};

// Throws InputError ("settings", "step") when step_world would give more than
// kMaxSamplesPerRay samples along the volume's diagonal.
RayFrame make_frame(const Scene& scene, const View& view, const RenderSettings& settings,
                    double step_world);
constexpr double kMaxSamplesPerRay = 1 << 24;

// The world length of one step of the settings (step in units of the X spacing).
inline double step_length(const Scene& scene, const RenderSettings& settings) {
    return settings.step * scene.volume->spacing().x;
}

// Exit distance along the ray from the voxel-coordinate box [lo, hi] (per axis) that
// contains the point origin + t*dir.
inline double exit_distance(const Vec3& o, const Vec3& d, const double lo[3], const double hi[3],
                            const double spacing[3]) {
    const double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
    double t = 1e300;
    for (int a = 0; a < 3; ++a) {
        if (dd[a] > 0)
            t = std::min(t, (hi[a] * spacing[a] - oo[a]) / dd[a]);
        else if (dd[a] < 0)
            t = std::min(t, (lo[a] * spacing[a] - oo[a]) / dd[a]);
    }
    return t;
}

// Runs the ray function over every pixel; the image is identical for any thread count
// (every pixel is computed on its own; stats are integer sums).
// Sampler: GridSampler<T> or any type with the same sample(interp, x, y, z, gradient).
template <class RayFunction, class Sampler, class MakeRayFunction>
Image cast_rays(const RayFrame& frame, const View& view, bool skipping, const Sampler& sampler,
                MakeRayFunction make, RenderStats* stats) {
    const Scene& scene = *frame.scene;
    const RenderSettings& settings = *frame.settings;
    Image image(view.width, view.height);
    const auto gradient = [&](GridSample& s) { sampler.add_gradient(settings.interpolation, s); };
    const BrickGrid* bricks = scene.bricks.get();
    skipping = skipping && bricks && settings.interpolation != Interpolation::Cubic;
    const int tile = std::max(1, settings.tile_size);
    const int tiles_x = (view.width + tile - 1) / tile, tiles_y = (view.height + tile - 1) / tile;
    RayCounters counters;
    const double inv_sp[3] = {1 / frame.spacing[0], 1 / frame.spacing[1], 1 / frame.spacing[2]};
    const int64_t bsize = bricks ? bricks->brick_size() : 1;
    const double inv_bsize = 1.0 / double(bsize);
    const int64_t bmax[3] = {bricks ? bricks->brick_dims().x - 1 : 0,
                             bricks ? bricks->brick_dims().y - 1 : 0,
                             bricks ? bricks->brick_dims().z - 1 : 0};

    tbb::parallel_for(
        tbb::blocked_range<int>(0, tiles_x * tiles_y), [&](const tbb::blocked_range<int>& r) {
            int64_t n_samples = 0, n_skipped = 0, n_terminated = 0, n_rays = 0;
            RayFunction fn = make();
            for (int t = r.begin(); t != r.end(); ++t) {
                if (frame.settings->cancelled()) break;
                const int x0 = (t % tiles_x) * tile, y0 = (t / tiles_x) * tile;
                for (int py = y0; py < std::min(y0 + tile, view.height); ++py) {
                    for (int px = x0; px < std::min(x0 + tile, view.width); ++px) {
                        Vec3 o, d;
                        frame.camera.ray(px, py, &o, &d);
                        double t0, t1;
                        if (!clip_to_box(o, d, scene.box_max, &t0, &t1)) continue;
                        if (frame.camera.perspective) t0 = std::max(t0, 0.0);
                        if (t1 < t0) continue;
                        ++n_rays;
                        fn.begin();
                        const double step = frame.step;
                        const int64_t last_k = int64_t(std::floor((t1 - t0) / step + 1e-9));
                        const bool extra = t1 - (t0 + double(last_k) * step) > 1e-9 * step;
                        const int64_t count = last_k + 1 + (extra ? 1 : 0);
                        const auto position = [&](int64_t k) {
                            return k <= last_k ? t0 + double(k) * step : t1;
                        };
                        for (int64_t k = 0; k < count; ++k) {
                            const double tk = position(k);
                            const double x = (o.x + d.x * tk) * inv_sp[0],
                                         y = (o.y + d.y * tk) * inv_sp[1],
                                         z = (o.z + d.z * tk) * inv_sp[2];
                            if (skipping) {
                                // floor(x) / bsize == floor(x / bsize) for x >= 0; clamped.
                                const int64_t bx =
                                    std::clamp<int64_t>(int64_t(x * inv_bsize), 0, bmax[0]);
                                const int64_t by =
                                    std::clamp<int64_t>(int64_t(y * inv_bsize), 0, bmax[1]);
                                const int64_t bz =
                                    std::clamp<int64_t>(int64_t(z * inv_bsize), 0, bmax[2]);
                                const int64_t b = bricks->brick_index(bx, by, bz);
                                if (!fn.relevant(b)) {
                                    int64_t c[3] = {bx, by, bz};  // the brick being left
                                    int64_t next = k + 1, last = k;
                                    while (true) {
                                        const double lo[3] = {double(c[0] * bsize),
                                                              double(c[1] * bsize),
                                                              double(c[2] * bsize)};
                                        const double hi[3] = {double((c[0] + 1) * bsize),
                                                              double((c[1] + 1) * bsize),
                                                              double((c[2] + 1) * bsize)};
                                        const double t_exit =
                                            exit_distance(o, d, lo, hi, frame.spacing);
                                        // First position beyond the brick.
                                        next =
                                            std::max(int64_t(std::floor((t_exit - t0) / step)) + 1,
                                                     last + 1);
                                        if (next >= count) break;
                                        // Its brick: irrelevant and across one face, the
                                        // jump goes on from there.
                                        const double tn = position(next);
                                        const double p[3] = {(o.x + d.x * tn) * inv_sp[0],
                                                             (o.y + d.y * tn) * inv_sp[1],
                                                             (o.z + d.z * tn) * inv_sp[2]};
                                        int64_t n[3];
                                        int moved = 0;
                                        for (int a = 0; a < 3; ++a) {
                                            n[a] = std::clamp<int64_t>(int64_t(p[a] * inv_bsize), 0,
                                                                       bmax[a]);
                                            const int64_t step_a = n[a] - c[a];
                                            moved += step_a == 0
                                                         ? 0
                                                         : (step_a == 1 || step_a == -1 ? 1 : 2);
                                        }
                                        if (moved != 1 ||
                                            fn.relevant(bricks->brick_index(n[0], n[1], n[2])))
                                            break;
                                        c[0] = n[0], c[1] = n[1], c[2] = n[2];
                                        last = next;
                                    }
                                    // Then one back: the front of the segment that leaves the
                                    // last skipped brick.
                                    if (next - 1 > k) {
                                        // Position k still ends the segment that enters the
                                        // brick; the segments from k to next-1 lie inside the
                                        // skipped bricks and add nothing, so the ray function
                                        // forgets its front sample (gap) and resumes at next-1.
                                        GridSample s =
                                            sampler.sample(settings.interpolation, x, y, z, false);
                                        ++n_samples;
                                        if (!fn.visit(s, tk, position(k + 1) - tk, gradient)) break;
                                        fn.gap();
                                        ++n_skipped;
                                        k = next - 2;  // the loop's ++k lands on next - 1
                                        continue;
                                    }
                                }
                            }
                            GridSample s = sampler.sample(settings.interpolation, x, y, z, false);
                            ++n_samples;
                            const double to_next = k + 1 < count ? position(k + 1) - tk : 0.0;
                            if (!fn.visit(s, tk, to_next, gradient)) break;
                        }
                        if (fn.terminated()) ++n_terminated;
                        float* p = image.pixel(px, py);
                        fn.finish(p);
                    }
                }
            }
            counters.add(n_samples, n_skipped, n_terminated, n_rays);
        });
    counters.report(stats, frame.settings->cancelled());
    return image;
}

// Times a render and fills the common stats fields.
struct StatsTimer {
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    double ms() const {
        return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count();
    }
};

// The bookkeeping every render() shares: the settings validated, the stats reset and
// named, the total time measured, brightness applied once at the end.
class FrameScope {
  public:
    FrameScope(const std::string& renderer, const RenderSettings& settings, const View& view,
               RenderStats* stats)
        : settings_(settings), stats_(stats ? stats : &local_) {
        settings.validate();
        view.validate();
        *stats_ = RenderStats{};
        stats_->renderer = renderer;
        stats_->threads = tbb::this_task_arena::max_concurrency();
    }
    RenderStats& stats() { return *stats_; }
    double elapsed_ms() const { return total_.ms(); }
    Image finish(Image image) {
        apply_brightness(image, settings_.brightness);
        stats_->total_ms = total_.ms();
        return image;
    }

  private:
    const RenderSettings& settings_;
    RenderStats local_;
    RenderStats* stats_;
    StatsTimer total_;
};

}  // namespace vvis
