// Gradient of density per voxel (DESIGN.md section 3, "Gradient length").
//
// Central differences in physical units, (d[i+1] - d[i-1]) / (2 sx); at the borders the
// second-order one-sided difference (-3 d[0] + 4 d[1] - d[2]) / (2 sx) (mirrored at the far
// border), first order on an axis of two voxels, and 0 along an axis with a single voxel. Density
// is the volume's density map (stored * density_scale + density_offset clamped to [0, 1]); NaN
// voxels count as density 0, so no NaN reaches the gradients. The differences are taken in
// double and stored as float. Computed in parallel over z-slabs; every voxel is computed on
// its own, so the result does not depend on the thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "core/memory.h"

#include "core/volume.h"

namespace vvis {

struct float3 {
    float x = 0, y = 0, z = 0;
};

struct GradientField {
    Dims dims;
    LargeVector<float3> gradient;  // ∇density in 1/(world unit), voxel order as the Volume
    LargeVector<float> length;     // |∇density|
    float max_length = 0;          // largest |∇density| (0 for a constant volume)

    bool empty() const { return gradient.empty(); }
    size_t index(int64_t i, int64_t j, int64_t k) const {
        return size_t(i + dims.x * (j + dims.y * k));
    }
    const float3& at(int64_t i, int64_t j, int64_t k) const { return gradient[index(i, j, k)]; }
    float length_at(int64_t i, int64_t j, int64_t k) const { return length[index(i, j, k)]; }
    // Bytes held (16 per voxel), for memory budgets.
    size_t byte_count() const {
        return gradient.size() * sizeof(float3) + length.size() * sizeof(float);
    }
};

GradientField compute_gradients(const Volume& vol);

// The density map applied to one stored value, exactly as Volume::density: the same double
// arithmetic, clamped to [0, 1], NaN -> 0. Shared by the derived fields (gradients, bricks,
// histograms) so that they agree with Volume::density bit for bit.
template <class T>
inline double density_of(T stored, double scale, double offset) {
    const double v = double(stored);
    if (v != v) return 0.0;  // NaN
    const double d = v * scale + offset;
    return d < 0 ? 0.0 : (d > 1 ? 1.0 : d);
}

}  // namespace vvis
