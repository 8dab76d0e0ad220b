#include "core/gradient.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "core/progress.h"

namespace vvis {

namespace {

// The derivative along one axis as w1 (f(i1) - f(i0)) + w2 (f(i2) - f(i0)) (weights
// include 1/spacing; differences first, so a constant field gives exactly 0): central differences
// inside; at the borders the second-order one-sided formula (-3 f0 + 4 f1 - f2) / 2h, exact for
// parabolas like the central one, so the border normals are as accurate as the interior ones; first
// order on an axis of two voxels, 0 on an axis of one.
struct Stencil {
    int64_t i0 = 0, i1 = 0, i2 = 0;
    double w1 = 0, w2 = 0;
};

inline Stencil stencil(int64_t i, int64_t n, double spacing) {
    const double h = spacing;
    if (n == 1) return {};
    if (n == 2) return {0, 1, 0, 1 / h, 0};
    if (i == 0) return {0, 1, 2, 2 / h, -0.5 / h};
    if (i == n - 1) return {n - 1, n - 2, n - 3, -2 / h, 0.5 / h};
    return {i - 1, i + 1, i - 1, 0.5 / h, 0};
}

template <class T>
float gradient_slab(const T* voxels, const Volume& vol, int64_t k0, int64_t k1,
                    GradientField& out) {
    const Dims& n = vol.dims();
    const Spacing& s = vol.spacing();
    const double scale = vol.density_scale(), offset = vol.density_offset();
    const auto density = [&](int64_t i, int64_t j, int64_t k) {
        return density_of(voxels[vol.index(i, j, k)], scale, offset);
    };
    float slab_max = 0;
    for (int64_t k = k0; k < k1; ++k) {
        const Stencil sz = stencil(k, n.z, s.z);
        for (int64_t j = 0; j < n.y; ++j) {
            const Stencil sy = stencil(j, n.y, s.y);
            const size_t row = vol.index(0, j, k);
            for (int64_t i = 0; i < n.x; ++i) {
                const Stencil sx = stencil(i, n.x, s.x);
                const double fx = density(sx.i0, j, k), fy = density(i, sy.i0, k),
                             fz = density(i, j, sz.i0);
                const double gx = sx.w1 * (density(sx.i1, j, k) - fx) +
                                  (sx.w2 != 0 ? sx.w2 * (density(sx.i2, j, k) - fx) : 0.0);
                const double gy = sy.w1 * (density(i, sy.i1, k) - fy) +
                                  (sy.w2 != 0 ? sy.w2 * (density(i, sy.i2, k) - fy) : 0.0);
                const double gz = sz.w1 * (density(i, j, sz.i1) - fz) +
                                  (sz.w2 != 0 ? sz.w2 * (density(i, j, sz.i2) - fz) : 0.0);
                const float len = float(std::sqrt(gx * gx + gy * gy + gz * gz));
                out.gradient[row + size_t(i)] = {float(gx), float(gy), float(gz)};
                out.length[row + size_t(i)] = len;
                slab_max = std::max(slab_max, len);
            }
        }
    }
    return slab_max;
}

}  // namespace

GradientField compute_gradients(const Volume& vol) {
    GradientField field;
    if (vol.empty()) return field;
    const Dims n = vol.dims();
    field.dims = n;
    field.gradient.resize(size_t(vol.voxel_count()));
    field.length.resize(size_t(vol.voxel_count()));

    Progress progress("gradients", vol.voxel_count());
    std::mutex max_mutex;
    float max_length = 0;
    visit_voxels(vol, [&](const auto* voxels) {
        tbb::parallel_for(tbb::blocked_range<int64_t>(0, n.z, 1),
                          [&](const tbb::blocked_range<int64_t>& r) {
                              const float m = gradient_slab(voxels, vol, r.begin(), r.end(), field);
                              progress.advance(n.x * n.y * int64_t(r.size()));
                              // max is order independent: the result is thread-count free.
                              std::lock_guard<std::mutex> lock(max_mutex);
                              max_length = std::max(max_length, m);
                          });
    });
    progress.finish();
    field.max_length = max_length;
    return field;
}

}  // namespace vvis
