#include "core/bricks.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/progress.h"

namespace vvis {

namespace {
int64_t ceil_div(int64_t a, int64_t b) {
    return (a + b - 1) / b;
}

// Ranges of one brick over the voxels [i0, i1) x [j0, j1) x [k0, k1).
template <class T>
BrickRange brick_range(const T* voxels, const Volume& vol, const GradientField* gradients,
                       int64_t i0, int64_t i1, int64_t j0, int64_t j1, int64_t k0, int64_t k1) {
    const double scale = vol.density_scale(), offset = vol.density_offset();
    float dmin = 1, dmax = 0;
    // Gradient lengths as squares (length_of without its square root, which is monotonic:
    // the extremes' roots are the extremes of length_at, one root per brick, not per voxel).
    double g2min = 0, g2max = 0;
    const auto square = [&](size_t idx) {
        const float3 g = gradients->at(idx);
        const double x = g.x, y = g.y, z = g.z;
        return x * x + y * y + z * z;
    };
    if (gradients) g2min = g2max = square(vol.index(i0, j0, k0));
    for (int64_t k = k0; k < k1; ++k) {
        for (int64_t j = j0; j < j1; ++j) {
            const size_t row = vol.index(0, j, k);
            for (int64_t i = i0; i < i1; ++i) {
                const float d = float(density_of(voxels[row + size_t(i)], scale, offset));
                dmin = d < dmin ? d : dmin;
                dmax = d > dmax ? d : dmax;
            }
            if (gradients) {
                for (int64_t i = i0; i < i1; ++i) {
                    const double g2 = square(row + size_t(i));
                    g2min = g2 < g2min ? g2 : g2min;
                    g2max = g2 > g2max ? g2 : g2max;
                }
            }
        }
    }
    return {dmin, dmax, float(std::sqrt(g2min)), float(std::sqrt(g2max))};
}
}  // namespace

BrickGrid::BrickGrid(const Dims& voxel_dims, int brick_size)
    : voxel_dims_(voxel_dims), brick_size_(brick_size) {
    VVIS_CHECK(brick_size >= 1);
    VVIS_CHECK(voxel_dims.x > 0 && voxel_dims.y > 0 && voxel_dims.z > 0);
    brick_dims_ = {ceil_div(voxel_dims.x, brick_size), ceil_div(voxel_dims.y, brick_size),
                   ceil_div(voxel_dims.z, brick_size)};
    ranges_.resize(size_t(brick_dims_.count()));
}

BrickGrid build_bricks(const Volume& vol, const GradientField* gradients, int brick_size) {
    if (vol.empty()) return BrickGrid();
    if (gradients) VVIS_CHECK_EQ(gradients->count(), size_t(vol.voxel_count()));
    BrickGrid grid(vol.dims(), brick_size);
    grid.set_has_gradients(gradients != nullptr);
    const Dims n = vol.dims();
    const Dims nb = grid.brick_dims();
    Progress progress("bricks", vol.voxel_count());
    visit_voxels(vol, [&](const auto* voxels) {
        // One task per row of bricks (fixed by, bz); bricks are independent.
        tbb::parallel_for(
            tbb::blocked_range<int64_t>(0, nb.y * nb.z, 1),
            [&](const tbb::blocked_range<int64_t>& r) {
                for (int64_t row = r.begin(); row < r.end(); ++row) {
                    const int64_t by = row % nb.y, bz = row / nb.y;
                    for (int64_t bx = 0; bx < nb.x; ++bx) {
                        grid.brick(grid.brick_index(bx, by, bz)) = brick_range(
                            voxels, vol, gradients, grid.apron_begin(bx), grid.apron_end(bx, n.x),
                            grid.apron_begin(by), grid.apron_end(by, n.y), grid.apron_begin(bz),
                            grid.apron_end(bz, n.z));
                    }
                    const int64_t slabs = grid.owned_end(bz, n.z) - grid.owned_begin(bz);
                    const int64_t rows = grid.owned_end(by, n.y) - grid.owned_begin(by);
                    progress.advance(n.x * rows * slabs);
                }
            });
    });
    progress.finish();
    return grid;
}

}  // namespace vvis
