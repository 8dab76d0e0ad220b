// The shear-warp composite's slab bookkeeping (shearwarp.cpp [composite]): what of a slice
// does not depend on the scanline, the part of a sample's slab inside the box, and the
// samples of partial slabs just outside a slice. Internal to the shear-warp renderer; all
// inline, in namespace vvis::sw_composite.
#pragma once

#include <algorithm>
#include <cmath>

#include "cpu/shearwarp_rle.h"
#include "cpu/shearwarp_shade.h"

namespace vvis {
namespace sw_composite {

// What of a slice does not depend on the scanline: its index w, the u offset cu of its
// samples (u = x / scale + cu) and the pixels [x_lo, x_hi] whose samples lie inside
// [0, nu - 1]. The slab a sample stands for: positions u + t du, t in [s_lo, s_hi] slabs
// from the slice (du: u's change from one slice to the next in front-to-back order); the
// pixels [xf_lo, xf_hi] stay inside [0, nu - 1] all along it (the others' rays enter or
// leave the box through a u face within the slab: partial slabs, see slab_fraction), and
// [xe_lo, xe_hi] meet [0, nu - 1] somewhere along it.
struct SliceSpan {
    int w = 0;
    double cu = 0, du = 0;
    double s_lo = -0.5, s_hi = 0.5;  // the sample's slab, in slabs from the slice along du
    int x_lo = 0, x_hi = -1;
    int xf_lo = 0, xf_hi = -1;
    int xe_lo = 0, xe_hi = -1;
    int first = 0;  // a run [a, a + len) reaches pixels [scale a, scale (a + len)) + first
};

inline SliceSpan slice_span(const CompositeContext& c, int step) {
    const ShearWarpEncoding& e = *c.encoding;
    const SwFactor& f = c.factor;
    const double eps = 1e-9;
    SliceSpan s;
    s.w = f.increasing ? step : e.nw - 1 - step;
    s.cu = -f.tu + f.su * s.w;
    s.x_lo = std::max(0, int(std::ceil(f.scale * (0.0 - s.cu) - eps)));
    s.x_hi = std::min(f.width - 1, int(std::floor(f.scale * (e.nu - 1 - s.cu) + eps)));
    const double offset = e.linear ? 0.0 : 0.5;  // cells start at their voxel, voxels 1/2 before
    s.first = int(std::ceil(-f.scale * (offset + s.cu) - eps));
    s.du = f.increasing ? f.su : -f.su;
    // A slice's sample stands for the slab centred on it (the first and last slices': its
    // half inside the box): trapezoidal weights (1/2, 1, ..., 1, 1/2) along the ray.
    s.s_lo = step == 0 ? 0.0 : -0.5;
    s.s_hi = step + 1 == e.nw ? 0.0 : 0.5;
    const double U = e.nu - 1;
    const double mn = std::min(s.s_lo * s.du, s.s_hi * s.du),
                 mx = std::max(s.s_lo * s.du, s.s_hi * s.du);
    s.xf_lo = std::max(s.x_lo, int(std::ceil(f.scale * (-mn - s.cu) - eps)));
    s.xf_hi = std::min(s.x_hi, int(std::floor(f.scale * (U - mx - s.cu) + eps)));
    s.xe_lo = std::max(0, int(std::ceil(f.scale * (-mx - s.cu) - eps)));
    s.xe_hi = std::min(f.width - 1, int(std::floor(f.scale * (U - mn - s.cu) + eps)));
    return s;
}

// The length, in slabs, of the part of a sample's slab (positions (u + t du, v + t dv), t in
// [s_lo, s_hi]) inside the box [0, U] x [0, V] (U < 0 or V < 0: that axis unclipped):
// s_hi - s_lo inside, less where the ray enters or leaves the box through a side face
// within the slab. The reference integrates from exactly where a ray enters the box; a sample that
// stood for the whole slab there made the volume's side faces up to a slab thicker where
// rays leave and lost up to a slab where they enter, so that a ray inside the box for less
// than one slab got nothing (a missing line at the silhouette of an object cut by a face).
inline double slab_fraction(const SliceSpan& span, double u, double U, double v, double dv,
                            double V) {
    const double eps = 1e-9;  // as the pixel ranges' tolerance
    const double du = span.du;
    double lo = span.s_lo, hi = span.s_hi;
    const auto clip = [&](double q, double d, double Q) {
        if (d == 0) {
            if (q < -eps || q > Q + eps) hi = -1;
            return;
        }
        double a = -q / d, b = (Q - q) / d;
        if (a > b) std::swap(a, b);
        lo = std::max(lo, a), hi = std::min(hi, b);
    };
    if (U >= 0) clip(u, du, U);
    if (V >= 0) clip(v, dv, V);
    return std::max(0.0, hi - lo);
}

// composite_lit for a sample that stands for the fraction phi of its slab: opacity
// corrected to that length (classify/optics.h), colour scaled with it (for constant
// extinction the colour of a segment is its opacity times a constant; phi where the
// material does not absorb).
inline bool composite_part_lit(const CompositeContext& c, const ViewMaterial& vm, double phi,
                               float ndl, float* p) {
    if (!(phi > 0)) return false;  // a ray that only touches the box
    ViewMaterial m = vm;
    // correct_opacity(alpha, 1, phi) from the tabulated extinction: one exponential.
    // (ext may be infinite: then 1 for every phi > 0.)
    const float a = fast_segment_alpha(vm.ext * float(std::min(phi, 1.0)));
    const float k = vm.alpha > 0 ? a / vm.alpha : float(phi);
    for (int i = 0; i < 3; ++i) m.e[i] *= k, m.d[i] *= k, m.s[i] *= k;
    m.alpha = a;
    return composite_lit(c, m, ndl, p);
}
inline bool shade_composite_part(const CompositeContext& c, const ViewMaterial& vm, double phi,
                                 float gx, float gy, float gz, float* p) {
    return composite_part_lit(c, vm, phi, vm.lit ? n_dot_l(c, gx, gy, gz) : -1.0f, p);
}

// The sample at (u, v) in [0, nu - 1] x [0, nv - 1] of a slice, as composite_step takes it
// (linear: the cell's bilinear interpolation; nearest: the nearest voxel), in *m; false
// where no run holds it (transparent). For the few samples of partial slabs outside the
// pixel ranges: it looks up the run.
inline bool sample_at(const ShearWarpEncoding& e, const SwSlice& slice, double u, double v,
                      v4f* m) {
    const int r = std::min(e.linear ? int(v) : int(v + 0.5), e.nv - 1);
    const int k = std::min(e.linear ? int(u) : int(u + 0.5), e.nu - 1);
    for (int i = slice.row_begin[size_t(r)]; i < slice.row_begin[size_t(r) + 1]; ++i) {
        const SwRun& run = slice.runs[size_t(i)];
        if (k < run.start) return false;
        if (k >= run.start + run.length) continue;
        if (!e.linear) {
            *m = lanes(e.samples[size_t(run.data + k - run.start)]);
            return true;
        }
        const float fu = float(u - k), fv = r == e.nv - 1 ? 0.0f : float(v - r);
        const SwSample* t = e.samples.data() + run.data + 2 * (k - run.start);
        *m = lanes(t[0]) * ((1 - fu) * (1 - fv)) + lanes(t[2]) * (fu * (1 - fv)) +
             lanes(t[1]) * ((1 - fu) * fv) + lanes(t[3]) * (fu * fv);
        return true;
    }
    return false;
}

// Composites into open pixel x of a scanline the sample at (u, v) of a slice for the
// fraction phi of its slab (partial slabs outside the pixel ranges).
inline void composite_at(const CompositeContext& c, const SwSlice& slice, int x, double u, double v,
                         double phi, float* row, int* next, int* cover, ScanlineCounts* counts) {
    const ShearWarpEncoding& e = *c.encoding;
    cover[0] = std::min(cover[0], x), cover[1] = std::max(cover[1], x);
    v4f m;
    if (next_open(next, x) != x || !sample_at(e, slice, std::clamp(u, 0.0, double(e.nu - 1)),
                                              std::clamp(v, 0.0, double(e.nv - 1)), &m))
        return;
    ++counts->samples;
    const v4f g = e.gradients ? m : v4f{0, 0, 0, 0};
    const int mi = e.stored_materials ? int(m[0])
                                      : material_index(c, m[0] * (1.0f / 65535.0f),
                                                       g[1] * g[1] + g[2] * g[2] + g[3] * g[3]);
    if (!c.visible[size_t(mi)]) return;
    cover[2] = std::min(cover[2], x), cover[3] = std::max(cover[3], x);
    if (shade_composite_part(c, c.materials[c.material_id[size_t(mi)]], phi, g[1], g[2], g[3],
                             row + 4 * size_t(x))) {
        next[x] = x + 1;
        ++counts->terminated;
    }
}

}  // namespace sw_composite
}  // namespace vvis
