// shearwarp: the view factorisation, the front-to-back compositing of the run-length
// encoded slices into the intermediate image (the warp: shearwarp_warp.cpp; see shearwarp.h).
//
// Index: [factor] principal axis, shears, intermediate image size, sample distance;
// [tables] per-view materials and the shading kernels (shearwarp_shade.h); [composite] bands
// of intermediate scanlines (the slab bookkeeping: shearwarp_slab.h); [render].
#include "cpu/shearwarp.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "classify/optics.h"
#include "core/cpu_dispatch.h"
#include "core/error.h"
#include "core/memory.h"
#include "cpu/camera.h"
#include "cpu/shearwarp_rle.h"
#include "cpu/shearwarp_shade.h"
#include "cpu/shearwarp_slab.h"
#include "cpu/shearwarp_warp.h"

namespace vvis {

namespace {

double ms_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// ---- [factor] ----
using Factor = SwFactor;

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

// ---- [tables] and the shading kernels: shearwarp_shade.h ----
using namespace sw_composite;

constexpr int kBand = 16;         // intermediate scanlines composited together
constexpr int kPrefetchRows = 2;  // composite_step's prefetch distance, in slice rows

// v of intermediate scanline y in slice w, and the row of the slice that v in [0, nv - 1]
// samples (linear: the cell row; nearest: the voxel row): composite_step's and the band
// loop's, one definition.
inline double scanline_v(const Factor& f, int y, int w) {
    return y * (1.0 / f.scale) - f.tv + f.sv * w;
}
inline int slice_row(const ShearWarpEncoding& e, double v) {
    return std::min(e.linear ? int(v) : int(v + 0.5), e.nv - 1);
}

// composite_step: one slice (in front-to-back order) of intermediate scanline y.
// cover[0..1]: the pixels of the scanline whose rays meet the volume (an interval: the
// footprint of the sheared box is convex; pixels composited into count as well),
// cover[2..3]: an interval holding every pixel a sample was composited into (the rest stay
// exactly 0), both for the warp; *opaque once every pixel of the scanline is.
// (SliceSpan, slab_fraction and the partial-slab samples: shearwarp_slab.h.)

void composite_step(const CompositeContext& c, int y, const SliceSpan& span, float* row, int* next,
                    int* cover, bool* opaque, Pending* pending, float* ndl,
                    ScanlineCounts* counts) {
    const ShearWarpEncoding& e = *c.encoding;
    const Factor& f = c.factor;
    const double inv_scale = 1.0 / f.scale;
    const double eps = 1e-9;
    const int w = span.w;
    const double U = e.nu - 1, V = e.nv - 1;
    const double p = scanline_v(f, y, w);           // v of the scanline in this slice
    const double dv = f.increasing ? f.sv : -f.sv;  // along the slab to the next slice
    const double cu = span.cu;
    const SwSlice& slice = e.slices[size_t(w)];
    // Outside the slice, the scanline's rays may still meet the box within the sample's
    // slab: then the slab's part inside, from the nearest row (slab_fraction).
    const double vmn = std::min(span.s_lo * dv, span.s_hi * dv),
                 vmx = std::max(span.s_lo * dv, span.s_hi * dv);
    if (p + vmx < -eps || p + vmn > V + eps) return;
    const double v = std::clamp(p, 0.0, V);
    const int x_lo = span.x_lo, x_hi = span.x_hi;
    if (p >= -eps && p <= V + eps) {
        cover[0] = std::min(cover[0], x_lo), cover[1] = std::max(cover[1], x_hi);
    } else {
        // Outside the slice: only the pixels whose slab meets the box for some length (at
        // a corner of the footprint a ray can leave through a u face before it enters
        // through the v face).
        double a = span.s_lo, b = span.s_hi;
        if (dv != 0) {
            const double t0 = -p / dv, t1 = (V - p) / dv;
            a = std::max(a, std::min(t0, t1)), b = std::min(b, std::max(t0, t1));
        }
        if (a < b) {
            const double mn = std::min(a * span.du, b * span.du),
                         mx = std::max(a * span.du, b * span.du);
            const int lo = std::max(span.xe_lo, int(std::floor(f.scale * (-mx - cu))) + 1);
            const int hi = std::min(span.xe_hi, int(std::ceil(f.scale * (U - mn - cu))) - 1);
            if (lo <= hi) cover[0] = std::min(cover[0], lo), cover[1] = std::max(cover[1], hi);
        }
    }
    // An opaque scanline needs only its coverage.
    if (*opaque) return;
    // The row of the slice the scanline samples (linear: the cell row; nearest: the voxel
    // row), and its runs. A row without runs (most of them, for a compact object) costs no
    // walk of the pixel links.
    const int r = slice_row(e, v);  // v >= 0
    const int kb = slice.row_begin[size_t(r)], ke = slice.row_begin[size_t(r) + 1];
    if (kb == ke) return;
    // The pixels left and right of the slice whose rays meet the box within their slab
    // (entering or leaving through a u face): the part inside, from the slice's first or
    // last column.
    // (An opaque pixel was covered when it got its samples: skipped before any arithmetic.)
    for (int x = x_lo - 1; x >= span.xe_lo; --x) {
        if (next_open(next, x) != x) continue;
        const double u = x * inv_scale + cu, phi = slab_fraction(span, u, U, p, dv, V);
        if (!(phi > 0)) break;
        composite_at(c, slice, x, u, v, phi, row, next, cover, counts);
    }
    for (int x = std::max(x_hi + 1, x_lo); x <= span.xe_hi; ++x) {
        if (next_open(next, x) != x) continue;
        const double u = x * inv_scale + cu, phi = slab_fraction(span, u, U, p, dv, V);
        if (!(phi > 0)) break;
        composite_at(c, slice, x, u, v, phi, row, next, cover, counts);
    }
    // Whether every pixel's slab lies inside (else slab_fraction for those outside
    // [xf_lo, xf_hi], and for all where the rays enter or leave through a v face).
    const bool row_full = p >= -vmn - eps && p <= V - vmx + eps;
    const auto full = [&](int x) { return row_full && x >= span.xf_lo && x <= span.xf_hi; };
    const auto part = [&](int x) { return slab_fraction(span, x * inv_scale + cu, U, p, dv, V); };
    // The materials of a whole slab (the first and last slice: half of one).
    const ViewMaterial* mats = span.s_hi - span.s_lo < 1 ? c.half_materials : c.materials;
    if (x_lo > x_hi || (*opaque = next_open(next, 0) >= f.width)) return;
    // Every pixel the row's runs reach, [xa of the first, xb of the last], is opaque (as
    // behind the front of a compact object): the runs need not be walked.
    const SwRun &run0 = slice.runs[size_t(kb)], &run1 = slice.runs[size_t(ke) - 1];
    const int xb1 = std::min(x_hi, f.scale * (run1.start + run1.length) + span.first - 1);
    const int x_first = next_open(next, std::max(x_lo, f.scale * run0.start + span.first));
    if (x_first > xb1) return;
    // The first sample this walk takes is most often a cache miss (a new slice each step);
    // the row kPrefetchRows further on is the one scanline y + kPrefetchRows reads in this
    // slice two scanlines later in the same step (at scale 1; at scale s, scanline
    // y + kPrefetchRows s), and its walk mostly starts near this one's:
    // prefetching the samples of its run at this walk's first column took the 256^3
    // sphere's frame (linear, one thread, 8 views) from 3.20-3.35 to 2.79-2.90 ms and left
    // Marschner-Lobb's unchanged. Prefetching every sample of the band's rows a slice ahead
    // was slower (it fetches those behind opaque pixels), and so was finding the first open
    // pixel of that row's runs exactly (the link walks cost more than they saved).
    if (r + kPrefetchRows < e.nv) {
        const int k0 = slice.row_begin[size_t(r + kPrefetchRows)],
                  k1 = slice.row_begin[size_t(r + kPrefetchRows) + 1];
        const int uf = (x_first - span.first) / f.scale;
        for (int k = k0; k < k1; ++k) {
            const SwRun& run = slice.runs[size_t(k)];
            if (run.start + run.length <= uf) continue;
            __builtin_prefetch(e.samples.data() + run.data +
                               (e.linear ? 2 : 1) * (std::max(uf, run.start) - run.start));
            break;
        }
    }
    cover[2] = std::min(cover[2], x_first), cover[3] = std::max(cover[3], xb1);
    int n = 0;  // visible samples in pending
    if (e.linear) {
        const int v0 = r;
        const float fv = v0 == e.nv - 1 ? 0.0f : float(v - v0);
        const auto sample = [&](const SwRun& run, int x) {
            const int a = run.start, len = run.length;
            const double u = x * inv_scale + cu;
            // floor(u) for u > -1 as a truncation (std::floor is a long SSE2 emulation);
            // where u + 1 rounds up to an integer, fu is clamped to 0.
            const int u0 = std::clamp(int(u + 1.0) - 1, a, a + len - 1);
            const float fu = std::clamp(float(u - u0), 0.0f, 1.0f);
            // The cell's taps (u0, v0), (u0, v0+1), (u0+1, v0), (u0+1, v0+1), contiguous.
            const SwSample* t = e.samples.data() + run.data + 2 * (u0 - a);
            // (density, g) of the four taps as one 4-vector each.
            const v4f m = lanes(t[0]) * ((1 - fu) * (1 - fv)) + lanes(t[2]) * (fu * (1 - fv)) +
                          lanes(t[1]) * ((1 - fu) * fv) + lanes(t[3]) * (fu * fv);
            const v4f g = e.gradients ? m : v4f{0, 0, 0, 0};
            const float gg = g[1] * g[1] + g[2] * g[2] + g[3] * g[3];
            const int mi = material_index(c, m[0] * (1.0f / 65535.0f), gg);
            ++counts->samples;
            // Kept for the second pass only if visible: appended without a branch.
            pending[n] = Pending{g, x, mi};
            n += c.visible[size_t(mi)];
        };
        // Intermediate scale 1 (the default): pixel x of run [a, a + len) samples cell
        // a + (x - a - first) at u offset fu = first + cu, the same for the whole slice row,
        // so the weights are the row's four products (the standard shear-warp property,
        // Lacroute & Levoy 1994 section 3.1) and the taps follow x.
        const float fu1 = std::clamp(float(span.first + cu), 0.0f, 1.0f);
        const float w00 = (1 - fu1) * (1 - fv), w10 = fu1 * (1 - fv), w01 = (1 - fu1) * fv,
                    w11 = fu1 * fv;
        // by_gradient: the TF has gradient bins (else the squared length is not needed).
        const auto sample1 = [&](const SwRun& run, int x, auto by_gradient) {
            const SwSample* t = e.samples.data() + run.data + 2 * (x - run.start - span.first);
            const v4f m =
                lanes(t[0]) * w00 + lanes(t[2]) * w10 + lanes(t[1]) * w01 + lanes(t[3]) * w11;
            const v4f g = e.gradients ? m : v4f{0, 0, 0, 0};
            int mi = c.table->density_bin(m[0] * (1.0f / 65535.0f));
            if constexpr (decltype(by_gradient)::value) {
                const float gg = g[1] * g[1] + g[2] * g[2] + g[3] * g[3];
                mi += c.table->gradient_bin(std::sqrt(gg) * (1.0f / 32767.0f)) *
                      c.table->density_bins();
            }
            pending[n] = Pending{g, x, mi};
            n += c.visible[size_t(mi)];
        };
        // Linear: a narrow TF band leaves most samples of the kept cells transparent
        // (bundled sample: 68 %), and a test per sample in one pass was a branch
        // mispredicted about every other sample, each time stalling on the whole chain from
        // the taps to the material; in two passes (below) nothing waits on it.
        if (f.scale == 1) {
            int64_t walked = 0;
            const auto walk = [&](auto by_gradient) {
                walk_runs(slice, kb, ke, 1, span.first, x_first, x_hi, next,
                          [&](const SwRun& run, int x) {
                              ++walked;
                              sample1(run, x, by_gradient);
                          });
            };
            if (c.by_gradient)
                walk(std::true_type{});
            else
                walk(std::false_type{});
            counts->samples += walked;
        } else {
            walk_runs(slice, kb, ke, f.scale, span.first, x_first, x_hi, next, sample);
        }
    } else {
        // The voxel of pixel x is sample un - a of its run; its material as the encoding
        // stored it where it did (ML 128^3, one thread: composite 1.36-1.38 -> 1.31 ms).
        const bool stored = e.stored_materials;
        const auto take = [&](const SwRun& run, int un, int x) {
            const SwSample& s = e.samples[size_t(run.data + un - run.start)];
            ++counts->samples;
            const v4f m = lanes(s);
            const int mi = stored ? int(s.density)
                                  : material_index(c, m[0] * (1.0f / 65535.0f),
                                                   m[1] * m[1] + m[2] * m[2] + m[3] * m[3]);
            // (A kept voxel's material is visible: the count is for safety and costs no branch.)
            pending[n] = Pending{m, x, mi};
            n += c.visible[size_t(mi)];
        };
        if (f.scale == 1) {
            // Pixel x of run [a, a + len) takes voxel x - first, the pixels the walk gives
            // a run being exactly [a, a + len) + first (as for linear's sample1; the general
            // rounding below can differ from it only where u lies within 1e-9 of a tie
            // between two voxels). ML 128^3, one thread: composite 1.48 -> 1.37 ms.
            walk_runs(slice, kb, ke, 1, span.first, x_first, x_hi, next,
                      [&](const SwRun& run, int x) { take(run, x - span.first, x); });
        } else {
            walk_runs(slice, kb, ke, f.scale, span.first, x_first, x_hi, next,
                      [&](const SwRun& run, int x) {
                          const int a = run.start, len = run.length;
                          // floor(s + 0.5) for s = x / scale + cu > -1.5, as a truncation
                          // (no std::floor).
                          take(run, std::clamp(int(x * inv_scale + cu + 1.5) - 1, a, a + len - 1),
                               x);
                      });
        }
    }
    // Two passes, both modes: the walk classifies every sample and keeps the visible ones
    // (without a branch), then those are lit (the gradients normalised four at a time,
    // n_dot_l_rows) and composited. Each pixel gets at most one sample of the row and the
    // walk only moves right, so setting the links of the pixels made opaque afterwards
    // changes nothing. Nearest took its samples in one pass before; the scalar square root
    // and division per sample were then its longest chain (ML 128^3, one thread: composite
    // 2.53 -> 2.34 ms; linear 2.82 -> 2.69).
    n_dot_l_rows(c, pending, n, ndl);
    for (int i = 0; i < n; ++i) {
        const Pending& q = pending[i];
        float* px = row + 4 * size_t(q.x);
        const uint32_t id = c.material_id[size_t(q.material)];
        if (full(q.x) ? composite_lit(c, mats[id], ndl[i], px)
                      : composite_part_lit(c, c.materials[id], part(q.x), ndl[i], px)) {
            next[q.x] = q.x + 1;
            ++counts->terminated;
        }
    }
}

// A band of intermediate scanlines [y0, y1), slice by slice: the slices' rows that the band
// needs are contiguous in the encoding and the band's pixels stay in cache, while every
// pixel still sees the same samples in the same order as on its own (so the image does not
// depend on the banding or the thread count). next: (y1 - y0) x (width + 1) links.
// Compiled for x86-64-v3 and the baseline (core/cpu_dispatch.h: the same image either way),
// with everything it calls inlined (flatten), so that all of it is compiled for both.
VVIS_CPU_CLONES __attribute__((flatten)) void composite_band(const CompositeContext& c, int y0,
                                                             int y1, float* inter, int* next,
                                                             int* cover, Pending* pending,
                                                             float* ndl, ScanlineCounts* counts) {
    const int W = c.factor.width;
    bool opaque[kBand];
    for (int y = y0; y < y1; ++y) {
        int* n = next + size_t(y - y0) * size_t(W + 1);
        for (int x = 0; x <= W; ++x) n[x] = x;
        int* cv = cover + 4 * size_t(y);
        cv[0] = cv[2] = W, cv[1] = cv[3] = -1;
        opaque[y - y0] = false;
    }
    const Factor& f = c.factor;
    const double dv = f.increasing ? f.sv : -f.sv, V = c.encoding->nv - 1;
    for (int step = 0; step < c.encoding->nw; ++step) {
        const SliceSpan span = slice_span(c, step);
        // The band's scanlines whose slab meets the slice's rows (composite_step's first
        // test, which stays: these bounds are widened by a row each way): the others, the
        // band's rows above or below the slice, cost no call. The slab reaches v from
        // p + vmn to p + vmx, p = y / scale - tv + sv w.
        const double vmn = std::min(span.s_lo * dv, span.s_hi * dv),
                     vmx = std::max(span.s_lo * dv, span.s_hi * dv);
        const double base = f.tv - f.sv * span.w;
        const double ya = std::floor(f.scale * (base - vmx - 1e-9)) - 1,
                     yb = std::ceil(f.scale * (base + V - vmn + 1e-9)) + 1;
        const int y_begin = ya > y0 ? (ya < y1 ? int(ya) : y1) : y0;
        const int y_end = yb < y1 - 1 ? (yb >= y0 ? int(yb) + 1 : y0) : y1;
        const SwSlice& slice = c.encoding->slices[size_t(span.w)];
        for (int y = y_begin; y < y_end; ++y) {
            // A scanline inside the slice whose row has no runs only widens its coverage:
            // composite_step's first steps, without the call (the 256^3 sphere: 62 % of
            // steps, composite 2.2 -> 2.1 ms).
            const double p = scanline_v(f, y, span.w);
            if (p >= -1e-9 && p <= V + 1e-9) {
                const int r = slice_row(*c.encoding, std::clamp(p, 0.0, V));
                if (r < slice.first_row || r > slice.last_row) {
                    int* cv = cover + 4 * size_t(y);
                    cv[0] = std::min(cv[0], span.x_lo), cv[1] = std::max(cv[1], span.x_hi);
                    continue;
                }
            }
            composite_step(c, y, span, inter + 4 * size_t(y) * size_t(W),
                           next + size_t(y - y0) * size_t(W + 1), cover + 4 * size_t(y),
                           &opaque[y - y0], pending, ndl, counts);
        }
    }
}

}  // namespace

// ---- [render] ----
ShearWarpRenderer::ShearWarpRenderer() = default;
ShearWarpRenderer::ShearWarpRenderer(ShearWarpOptions options) {
    set_options(options);
}
ShearWarpRenderer::~ShearWarpRenderer() = default;

void ShearWarpRenderer::set_options(const ShearWarpOptions& options) {
    RenderSettings check;
    check.shearwarp = options;
    check.validate();  // the ranges of RenderSettings::shearwarp
    std::lock_guard<std::mutex> lock(mutex_);
    fixed_options_ = true;
    apply_options(options);
}

void ShearWarpRenderer::apply_options(const ShearWarpOptions& options) {
    // The encodings depend on the min-opacity (which runs are kept), not on the scale.
    if (options.min_opacity != options_.min_opacity) {
        for (auto& axis : cache_)
            for (auto& slot : axis) slot.reset();
        materials_.reset();
    }
    options_ = options;
}

std::shared_ptr<const ShearWarpEncoding> ShearWarpRenderer::encoding(const Scene& scene, int axis,
                                                                     bool linear, bool* built) {
    // A new classification (TF), volume or gradient field invalidates every encoding.
    const bool same = cache_classification_ == scene.classification.get() &&
                      cache_owner_.lock() == scene.classification &&
                      cache_volume_ == scene.volume && cache_gradients_ == scene.gradients.get() &&
                      cache_gradients_owner_.lock() == scene.gradients;
    if (!same) {
        for (auto& a : cache_)
            for (auto& slot : a) slot.reset();
        materials_.reset();
        cache_classification_ = scene.classification.get();
        cache_owner_ = scene.classification;
        cache_volume_ = scene.volume;
        cache_gradients_ = scene.gradients.get();
        cache_gradients_owner_ = scene.gradients;
    }
    std::shared_ptr<const ShearWarpEncoding>& slot = cache_[axis][linear ? 1 : 0];
    if (built) *built = !slot;
    voxels_ms_ = 0;
    if (!slot) {
        const SwVoxels* field = voxel_field_for(scene);
        slot = std::make_shared<const ShearWarpEncoding>(
            build_shearwarp_encoding(scene, axis, linear, options_.min_opacity, field,
                                     field ? bins_for(scene, *field) : nullptr));
    }
    return slot;
}

const SwBins* ShearWarpRenderer::bins_for(const Scene& scene, const SwVoxels& field) {
    const MaterialTable& table = scene.classification->materials();
    if (table.gradient_bins() <= 1) return nullptr;  // planned from the stored values
    if (bins_ && bins_->density_bins == table.density_bins() &&
        bins_->gradient_bins == table.gradient_bins())
        return bins_.get();
    bins_.reset();
    const uint64_t bytes = uint64_t(scene.volume->dims().count()) * 2 * sizeof(uint16_t);
    if (bytes > available_memory_bytes() / 8) return nullptr;
    bins_ = std::make_shared<const SwBins>(build_shearwarp_bins(*scene.volume, field, table));
    voxels_ms_ += bins_->build_ms;
    return bins_.get();
}

const SwVoxels* ShearWarpRenderer::voxel_field_for(const Scene& scene) {
    const bool has_gradients = scene.gradients && !scene.gradients->empty();
    const bool same = has_gradients && voxels_ && voxels_volume_ == scene.volume &&
                      voxels_gradients_.lock() == scene.gradients;
    if (same) return voxels_.get();
    voxels_.reset();
    bins_.reset();  // made from the field
    // Without gradients the encodings read the voxels through a LUT (8/16 bit) about as
    // fast as a copy; with them, decoding and quantising the gradients is most of a build.
    const uint64_t bytes = uint64_t(scene.volume->dims().count()) * (sizeof(SwSample) + 2);
    if (!has_gradients || bytes > available_memory_bytes() / 4) return nullptr;
    voxels_ = std::make_shared<const SwVoxels>(
        build_shearwarp_voxels(*scene.volume, scene.gradients.get()));
    voxels_volume_ = scene.volume;
    voxels_gradients_ = scene.gradients;
    voxels_ms_ = voxels_->build_ms;
    return voxels_.get();
}

Image ShearWarpRenderer::render(const Scene& scene, const View& view,
                                const RenderSettings& settings, RenderStats* stats) {
    settings.validate();
    view.validate();
    if (view.perspective)
        throw InputError("settings", "perspective",
                         "the shearwarp renderer renders orthographic views only");
    std::lock_guard<std::mutex> lock(mutex_);
    if (!fixed_options_) apply_options(settings.shearwarp);  // validated with settings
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
    // Pixel indices of the intermediate image are 32-bit (the warp's vectors).
    if (double(f.width) * double(f.height) >= 2147483648.0)
        throw InputError("settings", "intermediate-scale",
                         "the intermediate image would have " + std::to_string(f.width) + " x " +
                             std::to_string(f.height) +
                             " pixels, more than 2^31: lower the intermediate scale");
    // Cubic reconstruction is not offered by the shear-warp: it samples linearly then.
    const bool linear = settings.interpolation != Interpolation::Nearest;
    bool built = false;
    const std::shared_ptr<const ShearWarpEncoding> enc = encoding(scene, f.axis, linear, &built);
    const MaterialTable& table = scene.classification->materials();
    if (!materials_)  // dropped with the encodings
        materials_ = std::make_shared<const SwMaterials>(
            sw_materials(table, SwRelevance(table, sp.x, options_.min_opacity)));
    const ViewTables tables = view_tables(*materials_, f.delta);
    st.setup_ms = ms_since(start);

    // sw_warp writes every pixel: no zero fill needed.
    Image image = Image::uninitialized(view.width, view.height);
    const auto composite_start = std::chrono::steady_clock::now();
    // The intermediate image comes uninitialised (from 1 MiB a reused block, without
    // page faults; core/memory.h): each
    // task zeroes its own scanlines before compositing them, in parallel and into the
    // cache the composite then works in.
    LargeVector<float> inter(size_t(4) * size_t(f.width) * size_t(f.height));
    const auto zero_rows = [&](int y0, int y1) {
        std::fill(inter.data() + size_t(4) * size_t(f.width) * size_t(y0),
                  inter.data() + size_t(4) * size_t(f.width) * size_t(y1), 0.0f);
    };
    CompositeContext c{enc.get(),
                       &table,
                       tables.materials.data(),
                       tables.half.data(),
                       materials_->id.data(),
                       materials_->visible.data(),
                       tables.specular.data(),
                       f,
                       {0, 0, 0},
                       float(settings.termination_threshold),
                       table.gradient_bins() > 1};
    // n = -g / |g|, so |n.l| = |g.l| / |g|: the sign does not matter (two-sided).
    const Vec3 light = camera.light();
    c.light[0] = float(light.x), c.light[1] = float(light.y), c.light[2] = float(light.z);
    std::atomic<int64_t> samples{0}, terminated{0};
    // Per intermediate row: the covered pixels and the pixels touched (composite_step).
    std::vector<int> cover(4 * size_t(f.height), 0);
    for (int y = 0; y < f.height; ++y)
        cover[4 * size_t(y)] = cover[4 * size_t(y) + 2] = 1;  // empty until composited
    if (dims.count() > 0 && enc->nw > 1) {
        const size_t pending_size = size_t(f.width);  // a row's visible samples
        tbb::parallel_for(tbb::blocked_range<int>(0, f.height, kBand),
                          [&](const tbb::blocked_range<int>& r) {
                              std::vector<int> next(size_t(kBand) * (size_t(f.width) + 1));
                              std::vector<Pending> pending(pending_size);
                              std::vector<float> ndl(pending_size);
                              ScanlineCounts counts;
                              int y = r.begin();
                              for (; y < r.end() && !settings.cancelled(); y += kBand) {
                                  const int y1 = std::min(y + kBand, r.end());
                                  zero_rows(y, y1);
                                  composite_band(c, y, y1, inter.data(), next.data(), cover.data(),
                                                 pending.data(), ndl.data(), &counts);
                              }
                              if (y < r.end())
                                  zero_rows(y, r.end());  // cancelled: the rest stays empty
                              samples += counts.samples;
                              terminated += counts.terminated;
                          });
    } else {
        zero_rows(0, f.height);
    }
    const double composite_ms = ms_since(composite_start);
    const auto warp_start = std::chrono::steady_clock::now();
    const double spacing[3] = {sp.x, sp.y, sp.z};
    sw_warp(f, camera, scene.box_max, spacing, inter.data(), cover, &image);
    apply_brightness(image, settings.brightness);
    const double warp_ms = ms_since(warp_start);

    last_.axis = f.axis;
    last_.intermediate_width = f.width;
    last_.intermediate_height = f.height;
    last_.rle_built = built;
    last_.rle_build_ms = built ? enc->build_ms : 0.0;
    last_.voxels_ms = voxels_ms_;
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
