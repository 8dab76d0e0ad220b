// shearwarp: the view factorisation, the front-to-back compositing of the run-length
// encoded slices into the intermediate image, and the warp (see shearwarp.h).
//
// Index: [factor] principal axis, shears, intermediate image size, sample distance;
// [tables] per-view materials; [composite] one intermediate scanline; [warp]; [render].
#include "cpu/shearwarp.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include "classify/optics.h"
#include "core/error.h"
#include "cpu/camera.h"
#include "cpu/shearwarp_rle.h"

namespace vvis {

namespace {

double ms_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// ---- [factor] ----
// Intermediate pixel (x, y) is the ray through (X, Y) = (x, y) / scale on the intermediate
// plane; it meets slice w at u = X - tu + su * w, v = Y - tv + sv * w (voxel units).
struct Factor {
    int axis = 2, axis_u = 0, axis_v = 1;
    double su = 0, sv = 0, tu = 0, tv = 0;
    bool increasing = true;  // front-to-back order runs w = 0, 1, ...
    double delta = 1;        // world distance between consecutive slices along a ray
    int scale = 1;
    int width = 0, height = 0;
};

Factor factor_view(const Camera& camera, const Volume& volume, int scale) {
    const Spacing sp = volume.spacing();
    const double spacing[3] = {sp.x, sp.y, sp.z};
    const double d[3] = {camera.forward.x, camera.forward.y, camera.forward.z};
    const double dv[3] = {d[0] / sp.x, d[1] / sp.y, d[2] / sp.z};
    Factor f;
    // Ties (a view exactly on a diagonal) go to the lower axis: |shear| = 1 then.
    f.axis = 0;
    for (int a = 1; a < 3; ++a)
        if (std::fabs(dv[a]) > std::fabs(dv[f.axis]) * (1 + 1e-12)) f.axis = a;
    shearwarp_slice_axes(f.axis, &f.axis_u, &f.axis_v);
    f.su = dv[f.axis_u] / dv[f.axis];
    f.sv = dv[f.axis_v] / dv[f.axis];
    f.increasing = dv[f.axis] > 0;
    f.delta = spacing[f.axis] / std::fabs(d[f.axis]);
    const Dims dims = volume.dims();
    const int64_t n[3] = {dims.x, dims.y, dims.z};
    const double last_w = double(n[f.axis] - 1);
    f.tu = std::max(0.0, f.su * last_w);
    f.tv = std::max(0.0, f.sv * last_w);
    f.scale = scale;
    // One spare zero column and row, so the warp's bilinear taps at the far edge are defined.
    f.width =
        int(std::floor(scale * (double(n[f.axis_u] - 1) + std::fabs(f.su) * last_w) + 1e-9)) + 2;
    f.height =
        int(std::floor(scale * (double(n[f.axis_v] - 1) + std::fabs(f.sv) * last_w) + 1e-9)) + 2;
    return f;
}

// ---- [tables] ----
// Per material-table cell for this view's sample distance: opacity and the material with
// its source terms multiplied by the emission weight (1 - exp(-tau delta)) / tau, so
// shade() of it is the premultiplied colour of the segment (optics.h).
struct ViewMaterial {
    Material weighted;
    float alpha = 0;
    bool visible = false;
    bool lit = false;
};

std::vector<ViewMaterial> view_materials(const MaterialTable& table, const SwRelevance& relevance,
                                         double delta) {
    std::vector<ViewMaterial> out(size_t(table.density_bins()) * size_t(table.gradient_bins()));
    for (int g = 0; g < table.gradient_bins(); ++g) {
        for (int d = 0; d < table.density_bins(); ++d) {
            ViewMaterial& vm = out[size_t(g) * size_t(table.density_bins()) + size_t(d)];
            if (!relevance.relevant(d, g)) continue;  // transparent (or below min_opacity)
            const Material& m = table.at_bins(d, g);
            const float w = float(segment_emission_weight(m.tau, delta));
            vm.weighted = m;
            vm.weighted.emission = {m.emission.r * w, m.emission.g * w, m.emission.b * w};
            vm.weighted.diffuse = {m.diffuse.r * w, m.diffuse.g * w, m.diffuse.b * w};
            vm.weighted.specular = {m.specular.r * w, m.specular.g * w, m.specular.b * w};
            vm.alpha = float(segment_alpha(m.tau, delta));
            vm.visible = true;
            vm.lit = m.needs_lighting();
        }
    }
    return out;
}

// ---- [composite] ----
struct CompositeContext {
    const ShearWarpEncoding* encoding;
    const MaterialTable* table;
    const ViewMaterial* materials;
    Factor factor;
    float light[3];
    float threshold;
    bool by_gradient;
};

struct ScanlineCounts {
    int64_t samples = 0, terminated = 0;
};

// Links over the scanline: next[x] is x for an open pixel, else a pixel further right
// that is nearer to the next open one (path compression, Lacroute & Levoy section 4.2).
inline int next_open(int* next, int x) {
    int root = x;
    while (next[root] != root) root = next[root];
    while (next[x] != root) {
        const int n = next[x];
        next[x] = root;
        x = n;
    }
    return root;
}

// Classifies, shades and composites one sample behind what pixel p holds; true once the
// pixel is opaque. density in [0, 1], g the quantised gradient (g / max * 32767).
inline bool composite_sample(const CompositeContext& c, float density, float gx, float gy, float gz,
                             float* p) {
    float length = 0;
    if (c.by_gradient || c.encoding->gradients) length = std::sqrt(gx * gx + gy * gy + gz * gz);
    const int db = c.table->density_bin(density);
    const int gb = c.by_gradient ? c.table->gradient_bin(length * (1.0f / 32767.0f)) : 0;
    const ViewMaterial& vm = c.materials[size_t(gb) * size_t(c.table->density_bins()) + size_t(db)];
    if (!vm.visible) return false;
    float n_dot_l = 0;
    if (vm.lit && length > 0)
        n_dot_l = std::fabs(gx * c.light[0] + gy * c.light[1] + gz * c.light[2]) / length;
    const Rgb q = shade(vm.weighted, n_dot_l, n_dot_l);  // headlight: h = l
    const float t = 1 - p[3];
    p[0] += t * q.r;
    p[1] += t * q.g;
    p[2] += t * q.b;
    p[3] += t * vm.alpha;
    return p[3] >= c.threshold;
}

// cover[0..1]: the pixels of the scanline whose rays meet the volume (an interval: the
// footprint of the sheared box is convex), for the warp.
void composite_scanline(const CompositeContext& c, int y, float* row, int* next, int* cover,
                        ScanlineCounts* counts) {
    const ShearWarpEncoding& e = *c.encoding;
    const Factor& f = c.factor;
    const double inv_scale = 1.0 / f.scale;
    const double eps = 1e-9;
    for (int x = 0; x <= f.width; ++x) next[x] = x;
    cover[0] = f.width, cover[1] = -1;
    bool opaque = false;
    for (int step = 0; step < e.nw; ++step) {
        const int w = f.increasing ? step : e.nw - 1 - step;
        double v = y * inv_scale - f.tv + f.sv * w;
        if (v < -eps || v > e.nv - 1 + eps) continue;
        v = std::clamp(v, 0.0, double(e.nv - 1));
        const double cu = -f.tu + f.su * w;
        // Pixels whose sample lies inside [0, nu - 1].
        const int x_lo = std::max(0, int(std::ceil(f.scale * (0.0 - cu) - eps)));
        const int x_hi = std::min(f.width - 1, int(std::floor(f.scale * (e.nu - 1 - cu) + eps)));
        cover[0] = std::min(cover[0], x_lo), cover[1] = std::max(cover[1], x_hi);
        // The last slice ends the rays; an opaque scanline needs only its coverage.
        if (step + 1 == e.nw || opaque || (opaque = next_open(next, 0) >= f.width)) continue;
        const SwSlice& slice = e.slices[size_t(w)];
        if (e.linear) {
            const int v0 = std::min(int(v), e.nv - 1);
            const float fv = v0 == e.nv - 1 ? 0.0f : float(v - v0);
            for (int k = slice.row_begin[size_t(v0)]; k < slice.row_begin[size_t(v0) + 1]; ++k) {
                const SwRun& run = slice.runs[size_t(k)];
                const int a = run.start, len = run.length;
                const int xa = std::max(x_lo, int(std::ceil(f.scale * (a - cu) - eps)));
                const int xb = std::min(x_hi, int(std::ceil(f.scale * (a + len - cu) - eps)) - 1);
                const SwSample* r0 = slice.data.data() + run.data;
                const SwSample* r1 = r0 + len + 1;
                for (int x = next_open(next, xa); x <= xb; x = next_open(next, x + 1)) {
                    const double u = x * inv_scale + cu;
                    const int u0 = std::clamp(int(std::floor(u)), a, a + len - 1);
                    const float fu = std::clamp(float(u - u0), 0.0f, 1.0f);
                    const SwSample* s0 = r0 + (u0 - a);
                    const SwSample* s1 = r1 + (u0 - a);
                    const float w00 = (1 - fu) * (1 - fv), w10 = fu * (1 - fv), w01 = (1 - fu) * fv,
                                w11 = fu * fv;
                    const auto mix = [&](auto get) {
                        return w00 * float(get(s0[0])) + w10 * float(get(s0[1])) +
                               w01 * float(get(s1[0])) + w11 * float(get(s1[1]));
                    };
                    const float density =
                        mix([](const SwSample& s) { return s.density; }) * (1.0f / 65535.0f);
                    float gx = 0, gy = 0, gz = 0;
                    if (e.gradients) {
                        gx = mix([](const SwSample& s) { return s.g[0]; });
                        gy = mix([](const SwSample& s) { return s.g[1]; });
                        gz = mix([](const SwSample& s) { return s.g[2]; });
                    }
                    ++counts->samples;
                    if (composite_sample(c, density, gx, gy, gz, row + 4 * size_t(x))) {
                        next[x] = x + 1;
                        ++counts->terminated;
                    }
                }
            }
        } else {
            const int vn = std::min(int(std::floor(v + 0.5)), e.nv - 1);
            for (int k = slice.row_begin[size_t(vn)]; k < slice.row_begin[size_t(vn) + 1]; ++k) {
                const SwRun& run = slice.runs[size_t(k)];
                const int a = run.start, len = run.length;
                const int xa = std::max(x_lo, int(std::ceil(f.scale * (a - 0.5 - cu) - eps)));
                const int xb =
                    std::min(x_hi, int(std::ceil(f.scale * (a + len - 0.5 - cu) - eps)) - 1);
                const SwSample* r0 = slice.data.data() + run.data;
                for (int x = next_open(next, xa); x <= xb; x = next_open(next, x + 1)) {
                    const int un =
                        std::clamp(int(std::floor(x * inv_scale + cu + 0.5)), a, a + len - 1);
                    const SwSample& s = r0[un - a];
                    ++counts->samples;
                    if (composite_sample(c, float(s.density) * (1.0f / 65535.0f), s.g[0], s.g[1],
                                         s.g[2], row + 4 * size_t(x))) {
                        next[x] = x + 1;
                        ++counts->terminated;
                    }
                }
            }
        }
    }
}

// ---- [warp] ----
// Final pixel -> intermediate position is affine: the ray through the pixel meets the
// intermediate plane at X = u_P - w_P su + tu (likewise Y), P the pixel's point on the
// camera plane in voxel units.
// A pixel whose ray misses the box of voxel centres stays empty (as in the ray casters);
// taps outside the scanline's coverage are left out and the weights renormalised, so the
// silhouette stays sharp instead of fading over one intermediate pixel.
void warp(const Factor& f, const Camera& camera, const double box_max[3], const Volume& volume,
          const std::vector<float>& inter, const std::vector<int>& cover, Image* image) {
    const Spacing sp = volume.spacing();
    const auto intermediate = [&](double px, double py, double* x, double* y) {
        Vec3 o, d;
        camera.ray(px, py, &o, &d);
        const double p[3] = {o.x / sp.x, o.y / sp.y, o.z / sp.z};
        *x = f.scale * (p[f.axis_u] - p[f.axis] * f.su + f.tu);
        *y = f.scale * (p[f.axis_v] - p[f.axis] * f.sv + f.tv);
    };
    double x00, y00, x10, y10, x01, y01;
    intermediate(0, 0, &x00, &y00);
    intermediate(1, 0, &x10, &y10);
    intermediate(0, 1, &x01, &y01);
    const double dxx = x10 - x00, dyx = y10 - y00, dxy = x01 - x00, dyy = y01 - y00;
    const int W = f.width, H = f.height;
    tbb::parallel_for(tbb::blocked_range<int>(0, image->height, 8), [&](const tbb::blocked_range<
                                                                        int>& r) {
        for (int py = r.begin(); py != r.end(); ++py) {
            float* out = image->pixel(0, py);
            for (int px = 0; px < image->width; ++px, out += 4) {
                const double x = x00 + px * dxx + py * dxy, y = y00 + px * dyx + py * dyy;
                if (!(x > -1 && y > -1 && x < W && y < H)) continue;
                Vec3 o, d;
                camera.ray(px, py, &o, &d);
                double t0, t1;
                if (!clip_to_box(o, d, box_max, &t0, &t1)) continue;
                const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
                const float fx = float(x - x0), fy = float(y - y0);
                const float wt[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
                const int xs[4] = {x0, x0 + 1, x0, x0 + 1}, ys[4] = {y0, y0, y0 + 1, y0 + 1};
                float acc[4] = {0, 0, 0, 0}, weight = 0;
                for (int k = 0; k < 4; ++k) {
                    if (ys[k] < 0 || ys[k] >= H || xs[k] < cover[2 * size_t(ys[k])] ||
                        xs[k] > cover[2 * size_t(ys[k]) + 1])
                        continue;
                    const float* p = inter.data() + 4 * (size_t(ys[k]) * size_t(W) + size_t(xs[k]));
                    for (int ch = 0; ch < 4; ++ch) acc[ch] += wt[k] * p[ch];
                    weight += wt[k];
                }
                if (!(weight > 1e-6f)) continue;
                for (int ch = 0; ch < 4; ++ch) out[ch] = acc[ch] / weight;
            }
        }
    });
}

}  // namespace

// ---- [render] ----
ShearWarpRenderer::ShearWarpRenderer(ShearWarpOptions options) {
    set_options(options);
}
ShearWarpRenderer::~ShearWarpRenderer() = default;

void ShearWarpRenderer::set_options(const ShearWarpOptions& options) {
    if (!(options.min_opacity >= 0 && options.min_opacity <= 1))
        throw InputError("settings", "min-opacity", "must lie in [0, 1]");
    if (options.intermediate_scale < 1 || options.intermediate_scale > 8)
        throw InputError("settings", "intermediate-scale", "must be an integer in 1..8");
    std::lock_guard<std::mutex> lock(mutex_);
    if (options.min_opacity != options_.min_opacity)
        for (auto& axis : cache_)
            for (auto& slot : axis) slot.reset();
    options_ = options;
}

std::shared_ptr<const ShearWarpEncoding> ShearWarpRenderer::encoding(const Scene& scene, int axis,
                                                                     bool linear, bool* built) {
    // A new classification (TF), volume or gradient field invalidates every encoding.
    const bool same = cache_classification_ == scene.classification.get() &&
                      cache_owner_.lock() == scene.classification &&
                      cache_volume_ == scene.volume && cache_gradients_ == scene.gradients.get();
    if (!same) {
        for (auto& a : cache_)
            for (auto& slot : a) slot.reset();
        cache_classification_ = scene.classification.get();
        cache_owner_ = scene.classification;
        cache_volume_ = scene.volume;
        cache_gradients_ = scene.gradients.get();
    }
    std::shared_ptr<const ShearWarpEncoding>& slot = cache_[axis][linear ? 1 : 0];
    if (built) *built = !slot;
    if (!slot)
        slot = std::make_shared<const ShearWarpEncoding>(
            build_shearwarp_encoding(scene, axis, linear, options_.min_opacity));
    return slot;
}

Image ShearWarpRenderer::render(const Scene& scene, const View& view,
                                const RenderSettings& settings, RenderStats* stats) {
    settings.validate();
    view.validate();
    if (view.perspective)
        throw InputError("settings", "perspective",
                         "the shearwarp renderer renders orthographic views only");
    std::lock_guard<std::mutex> lock(mutex_);
    const auto start = std::chrono::steady_clock::now();
    RenderStats local;
    RenderStats& st = stats ? *stats : local;
    st = RenderStats{};
    st.renderer = name();
    st.threads = tbb::this_task_arena::max_concurrency();
    last_ = ShearWarpFrame{};

    const Volume& volume = *scene.volume;
    const Dims dims = volume.dims();
    const Spacing sp = volume.spacing();
    const double extent =
        std::max({double(dims.x) * sp.x, double(dims.y) * sp.y, double(dims.z) * sp.z});
    const Camera camera = make_camera(view, scene.box_max, extent);
    const Factor f = factor_view(camera, volume, options_.intermediate_scale);
    // Cubic reconstruction is not offered by the shear-warp: it samples linearly then.
    const bool linear = settings.interpolation != Interpolation::Nearest;
    bool built = false;
    const std::shared_ptr<const ShearWarpEncoding> enc = encoding(scene, f.axis, linear, &built);
    const MaterialTable& table = scene.classification->materials();
    const SwRelevance relevance(table, sp.x, options_.min_opacity);
    const std::vector<ViewMaterial> materials = view_materials(table, relevance, f.delta);
    st.setup_ms = ms_since(start);

    Image image(view.width, view.height);
    const auto composite_start = std::chrono::steady_clock::now();
    std::vector<float> inter(size_t(4) * size_t(f.width) * size_t(f.height), 0.0f);
    CompositeContext c{enc.get(),
                       &table,
                       materials.data(),
                       f,
                       {0, 0, 0},
                       float(settings.termination_threshold),
                       table.gradient_bins() > 1};
    // n = -g / |g|, so |n.l| = |g.l| / |g|: the sign does not matter (two-sided).
    const Vec3 light = camera.light();
    c.light[0] = float(light.x), c.light[1] = float(light.y), c.light[2] = float(light.z);
    std::atomic<int64_t> samples{0}, terminated{0};
    std::vector<int> cover(2 * size_t(f.height), 0);
    for (int y = 0; y < f.height; ++y) cover[2 * size_t(y)] = 1;  // empty until composited
    if (dims.count() > 0 && enc->nw > 1) {
        tbb::parallel_for(
            tbb::blocked_range<int>(0, f.height, 2), [&](const tbb::blocked_range<int>& r) {
                std::vector<int> next(size_t(f.width) + 1);
                ScanlineCounts counts;
                for (int y = r.begin(); y != r.end() && !settings.cancelled(); ++y)
                    composite_scanline(c, y, inter.data() + 4 * size_t(y) * size_t(f.width),
                                       next.data(), cover.data() + 2 * size_t(y), &counts);
                samples += counts.samples;
                terminated += counts.terminated;
            });
    }
    const double composite_ms = ms_since(composite_start);
    const auto warp_start = std::chrono::steady_clock::now();
    warp(f, camera, scene.box_max, volume, inter, cover, &image);
    apply_brightness(image, settings.brightness);
    const double warp_ms = ms_since(warp_start);

    last_.axis = f.axis;
    last_.intermediate_width = f.width;
    last_.intermediate_height = f.height;
    last_.rle_built = built;
    last_.rle_build_ms = built ? enc->build_ms : 0.0;
    last_.composite_ms = composite_ms;
    last_.warp_ms = warp_ms;
    last_.voxels = dims.count();
    last_.samples = samples;
    last_.encoded = enc->encoded;
    st.render_ms = composite_ms + warp_ms;
    st.samples = samples;
    st.rays = dims.count();
    st.rays_terminated = terminated;
    st.bricks_skipped = int64_t(enc->nu) * enc->nv * enc->nw - enc->encoded;
    st.total_ms = ms_since(start);
    st.cancelled = settings.cancelled();
    return image;
}

}  // namespace vvis
