// Min-max bricks for empty-space skipping.
//
// The volume is cut into bricks of brick_size^3 voxels (the last brick on an axis may be
// smaller). Brick (bx, by, bz) owns voxels [b*bx, b*(bx+1)) on x (and likewise y, z); its
// ranges cover those voxels PLUS a one-voxel apron on every side (clamped to the volume), so
// a trilinear sample anywhere in the cells spanned by the brick's voxels — including the
// cells that join it to the next brick — lies within [min, max] (a trilinear sample is a
// convex combination of its eight corners; allow float rounding of the interpolation
// itself, a few ulp, when testing against the bounds).
// Densities are exactly Volume::density values (float); gradient ranges are over
// GradientField::length, 0 when no gradients are given.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/gradient.h"
#include "core/volume.h"

namespace vvis {

struct BrickRange {
    float density_min = 0, density_max = 0;
    float gradient_min = 0, gradient_max = 0;  // |∇density|; 0 without gradients
};

class BrickGrid {
  public:
    BrickGrid() = default;
    BrickGrid(const Dims& voxel_dims, int brick_size);

    int brick_size() const { return brick_size_; }
    const Dims& voxel_dims() const { return voxel_dims_; }
    const Dims& brick_dims() const { return brick_dims_; }  // bricks per axis
    int64_t brick_count() const { return brick_dims_.count(); }
    bool has_gradients() const { return has_gradients_; }
    void set_has_gradients(bool on) { has_gradients_ = on; }

    int64_t brick_index(int64_t bx, int64_t by, int64_t bz) const {
        return bx + brick_dims_.x * (by + brick_dims_.y * bz);
    }
    // The brick that owns voxel (i, j, k).
    int64_t brick_index_of_voxel(int64_t i, int64_t j, int64_t k) const {
        return brick_index(i / brick_size_, j / brick_size_, k / brick_size_);
    }

    const BrickRange& brick(int64_t index) const { return ranges_[size_t(index)]; }
    BrickRange& brick(int64_t index) { return ranges_[size_t(index)]; }
    const BrickRange& brick(int64_t bx, int64_t by, int64_t bz) const {
        return brick(brick_index(bx, by, bz));
    }
    const BrickRange& brick_at_voxel(int64_t i, int64_t j, int64_t k) const {
        return brick(brick_index_of_voxel(i, j, k));
    }

    // Voxel range [begin, end) owned by brick coordinate b on an axis of n voxels, and the
    // same range with its apron (clamped to [0, n)).
    int64_t owned_begin(int64_t b) const { return b * brick_size_; }
    int64_t owned_end(int64_t b, int64_t n) const { return std::min(n, (b + 1) * brick_size_); }
    int64_t apron_begin(int64_t b) const { return std::max<int64_t>(0, b * brick_size_ - 1); }
    int64_t apron_end(int64_t b, int64_t n) const { return std::min(n, (b + 1) * brick_size_ + 1); }

  private:
    Dims voxel_dims_;
    Dims brick_dims_;
    int brick_size_ = 8;
    bool has_gradients_ = false;
    std::vector<BrickRange> ranges_;
};

// Computes every brick's ranges in parallel. brick_size must be at least 1; gradients, when
// given, must have the volume's dims.
BrickGrid build_bricks(const Volume& vol, const GradientField* gradients, int brick_size = 8);

}  // namespace vvis
