#include "core/gradient.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <mutex>
#include <type_traits>

#include "core/error.h"
#include "core/progress.h"

namespace vvis {

namespace {

// The derivative along one axis as a sum of w (f(a) - f(b)) over at most four pairs, a and b
// relative to the voxel (weights include 1/spacing; differences first, so a constant field
// gives exactly 0). Central: one pair inside; at the borders the second-order one-sided
// formula (-3 f0 + 4 f1 - f2) / 2h as 2 (f1 - f0) / h - (f2 - f0) / 2h, exact for parabolas
// like the central one, so the border normals are as accurate as the interior ones; first
// order on an axis of two voxels, 0 on an axis of one. Fourth order (gradient.h): the
// five-point formulas, four-point on the faces, written as differences the same way.
struct Stencil {
    struct Pair {
        int64_t a = 0, b = 0;
        double w = 0;
    };
    Pair pair[4];
    int count = 0;
};

// Pairs at absolute positions t along the axis, stored relative to i.
Stencil make_stencil(int64_t i, std::initializer_list<Stencil::Pair> pairs) {
    Stencil st;
    for (const Stencil::Pair& p : pairs) st.pair[st.count++] = {p.a - i, p.b - i, p.w};
    return st;
}

Stencil central_stencil(int64_t i, int64_t n, double h) {
    if (n == 1) return {};
    if (n == 2) return make_stencil(i, {{1, 0, 1 / h}});
    if (i == 0) return make_stencil(i, {{1, 0, 2 / h}, {2, 0, -0.5 / h}});
    if (i == n - 1) return make_stencil(i, {{n - 2, n - 1, -2 / h}, {n - 3, n - 1, 0.5 / h}});
    return make_stencil(i, {{i + 1, i - 1, 0.5 / h}});
}

Stencil fourth_order_stencil(int64_t i, int64_t n, double h) {
    if (n < 5) return central_stencil(i, n, h);
    const double u = 1 / (12 * h);
    // On the border the third-order four-point formula -11 f0 + 18 f1 - 9 f2 + 2 f3 (the
    // weights of f1..f3 sum to 11; gradient.h says why not the five-point one).
    if (i == 0) return make_stencil(i, {{1, 0, 36 * u}, {2, 0, -18 * u}, {3, 0, 4 * u}});
    if (i == n - 1)
        return make_stencil(
            i, {{n - 2, n - 1, -36 * u}, {n - 3, n - 1, 18 * u}, {n - 4, n - 1, -4 * u}});
    // One voxel in: -3 f0 - 10 f1 + 18 f2 - 6 f3 + f4 (the others' weights sum to 10).
    if (i == 1) return make_stencil(i, {{0, 1, -3 * u}, {2, 1, 18 * u}, {3, 1, -6 * u}, {4, 1, u}});
    if (i == n - 2)
        return make_stencil(i, {{n - 1, n - 2, 3 * u},
                                {n - 3, n - 2, -18 * u},
                                {n - 4, n - 2, 6 * u},
                                {n - 5, n - 2, -u}});
    return make_stencil(i, {{i + 1, i - 1, 8 * u}, {i + 2, i - 2, -u}});
}

Stencil stencil(GradientFilter f, int64_t i, int64_t n, double h) {
    return f == GradientFilter::FourthOrder ? fourth_order_stencil(i, n, h)
                                            : central_stencil(i, n, h);
}

// The voxels whose stencil along an axis of n is the interior one: [lo, n - lo).
int64_t interior_start(GradientFilter f, int64_t n) {
    return f == GradientFilter::FourthOrder && n >= 5 ? 2 : 1;
}

// The sum in pair order from 0 (N = st.count when known, else -1), f at offsets along the
// axis scaled by stride.
template <int N, class F>
double apply(const Stencil& st, int64_t stride, F f) {
    const auto term = [&](int p) {
        return st.pair[p].w * (f(st.pair[p].a * stride) - f(st.pair[p].b * stride));
    };
    if constexpr (N == 1) return 0.0 + term(0);
    if constexpr (N == 2) return 0.0 + term(0) + term(1);
    double g = 0;
    for (int p = 0; p < st.count; ++p) g += term(p);
    return g;
}

// Returns the largest squared gradient length of the slab.
template <class T>
double gradient_slab(const T* voxels, const Volume& vol, GradientFilter filter, int64_t k0,
                     int64_t k1, GradientField& out) {
    const Dims& n = vol.dims();
    const Spacing& s = vol.spacing();
    const double scale = vol.density_scale(), offset = vol.density_offset();
    const int64_t sy_stride = n.x, sz_stride = n.x * n.y;
    const double inv_unit[3] = {1.0 / out.unit[0], 1.0 / out.unit[1], 1.0 / out.unit[2]};
    // The stencils along x, one per column, made once; the interior ones are all alike.
    std::vector<Stencil> sxs(size_t(n.x));
    for (int64_t i = 0; i < n.x; ++i) sxs[size_t(i)] = stencil(filter, i, n.x, s.x);
    const int64_t lo = std::min(interior_start(filter, n.x), n.x), hi = std::max(lo, n.x - lo);
    const Stencil inner = n.x > 2 ? sxs[size_t(lo)] : Stencil{};
    double slab_max = 0;
    for (int64_t k = k0; k < k1; ++k) {
        const Stencil sz = stencil(filter, k, n.z, s.z);
        for (int64_t j = 0; j < n.y; ++j) {
            const Stencil sy = stencil(filter, j, n.y, s.y);
            const size_t row = vol.index(0, j, k);
            const auto voxel = [&](int64_t i, const Stencil& sx, auto count) {
                const T* v = voxels + row + size_t(i);
                const auto f = [&](int64_t at) { return density_of(v[at], scale, offset); };
                const double gx = apply<decltype(count)::value>(sx, 1, f);
                const double gy = apply<-1>(sy, sy_stride, f);
                const double gz = apply<-1>(sz, sz_stride, f);
                uint16_t* h = out.packed.data() + 3 * (row + size_t(i));
                h[0] = float_to_half(float(gx * inv_unit[0]));
                h[1] = float_to_half(float(gy * inv_unit[1]));
                h[2] = float_to_half(float(gz * inv_unit[2]));
                // The square of length_of(decoded): its root is taken once, for the maximum.
                const double x = double(half_to_float(h[0]) * out.unit[0]),
                             y = double(half_to_float(h[1]) * out.unit[1]),
                             z = double(half_to_float(h[2]) * out.unit[2]);
                slab_max = std::max(slab_max, x * x + y * y + z * z);
            };
            const auto any = std::integral_constant<int, -1>();
            for (int64_t i = 0; i < lo; ++i) voxel(i, sxs[size_t(i)], any);
            if (inner.count == 1)
                for (int64_t i = lo; i < hi; ++i) voxel(i, inner, std::integral_constant<int, 1>());
            else
                for (int64_t i = lo; i < hi; ++i) voxel(i, inner, std::integral_constant<int, 2>());
            for (int64_t i = hi; i < n.x; ++i) voxel(i, sxs[size_t(i)], any);
        }
    }
    return slab_max;
}

}  // namespace

GradientField compute_gradients(const Volume& vol, GradientFilter filter) {
    GradientField field;
    field.filter = filter;
    if (vol.empty()) return field;
    const Dims n = vol.dims();
    field.dims = n;
    // 6 bytes per voxel: checked before allocating, so that a volume whose gradients do not
    // fit is an error naming the need, not the OOM killer minutes later.
    const uint64_t bytes = (3 * uint64_t(vol.voxel_count()) + 1) * sizeof(uint16_t);
    const uint64_t available = available_memory_bytes();
    if (bytes > available)
        throw InputError(vol.source.empty() ? std::string("volume") : vol.source, "gradients",
                         "the gradient field needs " + std::to_string(bytes >> 20) +
                             " MiB (6 bytes per voxel), " + std::to_string(available >> 20) +
                             " MiB are available: use a TF without lighting or gradient ranges "
                             "(and a renderer that reads no gradients), or a smaller volume");
    field.packed.resize(3 * size_t(vol.voxel_count()) + 1);
    field.packed.back() = 0;
    // The units (gradient.h): the densities the voxels take span `range`.
    const auto density = [&](double v) {
        return std::clamp(v * vol.density_scale() + vol.density_offset(), 0.0, 1.0);
    };
    double range = std::fabs(density(vol.value_max()) - density(vol.value_min()));
    if (!(range > 0) || !std::isfinite(range)) range = 1;
    const Spacing& sp = vol.spacing();
    constexpr double kHeadroom = 8192;  // 2^13: stored numbers up to 4.83 * 2^13 (gradient.h)
    field.unit[0] = float(range / (sp.x * kHeadroom));
    field.unit[1] = float(range / (sp.y * kHeadroom));
    field.unit[2] = float(range / (sp.z * kHeadroom));

    Progress progress("gradients", vol.voxel_count());
    std::mutex max_mutex;
    double max_square = 0;
    visit_voxels(vol, [&](const auto* voxels) {
        tbb::parallel_for(
            tbb::blocked_range<int64_t>(0, n.z, 1), [&](const tbb::blocked_range<int64_t>& r) {
                const double m = gradient_slab(voxels, vol, filter, r.begin(), r.end(), field);
                progress.advance(n.x * n.y * int64_t(r.size()));
                // max is order independent: the result is thread-count free.
                std::lock_guard<std::mutex> lock(max_mutex);
                max_square = std::max(max_square, m);
            });
    });
    progress.finish();
    field.max_length = float(std::sqrt(max_square));  // = the largest length_at
    return field;
}

}  // namespace vvis
