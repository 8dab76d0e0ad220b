#include "core/gradient.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "core/progress.h"

namespace vvis {

namespace {

// Neighbour indices along one axis and the distance between them in world units; distance
// 0 (a single voxel on this axis) means the derivative is 0.
struct Stencil {
    int64_t minus, plus;
    double distance;
};

inline Stencil stencil(int64_t i, int64_t n, double spacing) {
    const int64_t minus = i > 0 ? i - 1 : i;
    const int64_t plus = i + 1 < n ? i + 1 : i;
    return {minus, plus, double(plus - minus) * spacing};
}

inline double derivative(double d_plus, double d_minus, double distance) {
    return distance > 0 ? (d_plus - d_minus) / distance : 0.0;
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
                const double gx =
                    derivative(density(sx.plus, j, k), density(sx.minus, j, k), sx.distance);
                const double gy =
                    derivative(density(i, sy.plus, k), density(i, sy.minus, k), sy.distance);
                const double gz =
                    derivative(density(i, j, sz.plus), density(i, j, sz.minus), sz.distance);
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
