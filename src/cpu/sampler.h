// Reconstruction of density and gradient at a point inside the grid (voxel coordinates,
// voxel (i, j, k) at (i, j, k); the box of voxel centres is [0, n-1] on each axis).
//
// Densities follow the volume's density map per voxel (density_of: clamped to [0, 1],
// NaN -> 0), so a sample never leaves the range the min-max bricks bound.
//  - nearest: the closest voxel;
//  - linear: trilinear;
//  - cubic: separable Keys cubic convolution (a = -0.75; Keys 1981) over 4^3 voxels,
//    clamped at the borders, result clamped to [0, 1].
// Gradients: the precomputed voxel gradients (central or fourth-order, core/gradient.h),
// interpolated the same way (trilinear for linear and cubic, nearest for nearest); the
// gradient length is the length of the interpolated vector.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/gradient.h"
#include "core/volume.h"
#include "cpu/renderer.h"

namespace vvis {

struct GridSample {
    float density = 0;
    float gradient_length = 0;   // |grad|, 1/world unit
    float3 gradient;             // grad density (the normal is its negative)
    bool has_gradient = false;   // gradient and gradient_length are filled in
    double x = 0, y = 0, z = 0;  // where (voxel coordinates), for a gradient fetched later
};

template <class T>
class GridSampler {
  public:
    GridSampler(const Volume& v, const GradientField* g)
        : voxels_(v.voxels<T>()),
          gradients_(g),
          nx_(v.dims().x),
          ny_(v.dims().y),
          nz_(v.dims().z),
          scale_(v.density_scale()),
          offset_(v.density_offset()) {
        // When every stored value maps into [0, 1] (always for uint8, for uint16 within its
        // bits), mapping after interpolating equals interpolating mapped values: one
        // multiply-add per sample instead of eight clamped ones.
        map_after_ = !std::is_floating_point_v<T> && v.value_min() >= v.density_low() &&
                     v.value_max() <= v.density_high();
    }

    float density_at_voxel(int64_t i, int64_t j, int64_t k) const {
        return float(density_of(voxels_[index(i, j, k)], scale_, offset_));
    }

    GridSample sample(Interpolation interp, double x, double y, double z,
                      bool with_gradient) const {
        GridSample s;
        switch (interp) {
            case Interpolation::Nearest:
                s = nearest(x, y, z, with_gradient);
                break;
            case Interpolation::Linear:
                s = linear(x, y, z, with_gradient);
                break;
            case Interpolation::Cubic:
                if (with_gradient) s = linear(x, y, z, true);
                s.density = cubic(x, y, z);
                break;
        }
        s.x = x, s.y = y, s.z = z;
        return s;
    }

    // Fills in the gradient of a sample taken without it.
    void add_gradient(Interpolation interp, GridSample& s) const {
        if (s.has_gradient || !gradients_) return;
        const GridSample g = interp == Interpolation::Nearest ? nearest(s.x, s.y, s.z, true)
                                                              : linear(s.x, s.y, s.z, true);
        s.gradient = g.gradient;
        s.gradient_length = g.gradient_length;
        s.has_gradient = true;
    }

    GridSample nearest(double x, double y, double z, bool with_gradient) const {
        const int64_t i = clampi(int64_t(std::lround(x)), nx_),
                      j = clampi(int64_t(std::lround(y)), ny_),
                      k = clampi(int64_t(std::lround(z)), nz_);
        GridSample s;
        s.density = density_at_voxel(i, j, k);
        if (with_gradient && gradients_) {
            s.gradient = gradients_->at(index(i, j, k));
            s.gradient_length = length_of(s.gradient);
            s.has_gradient = true;
        }
        return s;
    }

    GridSample linear(double x, double y, double z, bool with_gradient) const {
        int64_t i0, j0, k0;
        double fx, fy, fz;
        split(x, nx_, &i0, &fx);
        split(y, ny_, &j0, &fy);
        split(z, nz_, &k0, &fz);
        const int64_t i1 = std::min(i0 + 1, nx_ - 1), j1 = std::min(j0 + 1, ny_ - 1),
                      k1 = std::min(k0 + 1, nz_ - 1);
        const size_t c[8] = {index(i0, j0, k0), index(i1, j0, k0), index(i0, j1, k0),
                             index(i1, j1, k0), index(i0, j0, k1), index(i1, j0, k1),
                             index(i0, j1, k1), index(i1, j1, k1)};
        const double w[8] = {(1 - fx) * (1 - fy) * (1 - fz),
                             fx * (1 - fy) * (1 - fz),
                             (1 - fx) * fy * (1 - fz),
                             fx * fy * (1 - fz),
                             (1 - fx) * (1 - fy) * fz,
                             fx * (1 - fy) * fz,
                             (1 - fx) * fy * fz,
                             fx * fy * fz};
        GridSample s;
        double d = 0;
        if (map_after_) {
            for (int n = 0; n < 8; ++n) d += w[n] * double(voxels_[c[n]]);
            d = std::clamp(d * scale_ + offset_, 0.0, 1.0);
        } else {
            for (int n = 0; n < 8; ++n) d += w[n] * density_of(voxels_[c[n]], scale_, offset_);
        }
        s.density = float(d);
        if (with_gradient && gradients_) {
            // The stored halves weighted four lanes at a time, then scaled to world units.
            Float4 sum = {0, 0, 0, 0};
            const uint16_t* h = gradients_->packed.data();
            for (int n = 0; n < 8; ++n) sum += float(w[n]) * halves_to_floats(h + 3 * c[n]);
            const double gx = double(sum[0]) * gradients_->unit[0],
                         gy = double(sum[1]) * gradients_->unit[1],
                         gz = double(sum[2]) * gradients_->unit[2];
            s.gradient = {float(gx), float(gy), float(gz)};
            s.gradient_length = float(std::sqrt(gx * gx + gy * gy + gz * gz));
            s.has_gradient = true;
        }
        return s;
    }

    float cubic(double x, double y, double z) const {
        int64_t i0, j0, k0;
        double fx, fy, fz;
        split(x, nx_, &i0, &fx);
        split(y, ny_, &j0, &fy);
        split(z, nz_, &k0, &fz);
        double wx[4], wy[4], wz[4];
        keys_weights(fx, wx);
        keys_weights(fy, wy);
        keys_weights(fz, wz);
        double sum = 0;
        for (int c = 0; c < 4; ++c) {
            const int64_t k = clampi(k0 - 1 + c, nz_);
            double plane = 0;
            for (int b = 0; b < 4; ++b) {
                const int64_t j = clampi(j0 - 1 + b, ny_);
                double row = 0;
                for (int a = 0; a < 4; ++a)
                    row += wx[a] * density_of(voxels_[index(clampi(i0 - 1 + a, nx_), j, k)], scale_,
                                              offset_);
                plane += wy[b] * row;
            }
            sum += wz[c] * plane;
        }
        return float(std::clamp(sum, 0.0, 1.0));
    }

    // Keys (1981) cubic convolution weights for the four voxels at offsets -1, 0, 1, 2 from
    // the cell's lower corner, fraction t in [0, 1), a = -0.75.
    static void keys_weights(double t, double w[4]) {
        constexpr double a = -0.75;
        const auto near = [](double s) { return ((a + 2) * s - (a + 3)) * s * s + 1; };  // |s| <= 1
        const auto far = [](double s) {
            return ((a * s - 5 * a) * s + 8 * a) * s - 4 * a;
        };  // 1 < |s| < 2
        w[0] = far(1 + t);
        w[1] = near(t);
        w[2] = near(1 - t);
        w[3] = far(2 - t);
    }

  private:
    size_t index(int64_t i, int64_t j, int64_t k) const { return size_t(i + nx_ * (j + ny_ * k)); }
    static int64_t clampi(int64_t i, int64_t n) { return i < 0 ? 0 : (i >= n ? n - 1 : i); }
    // Lower cell corner and fraction; the last cell absorbs the upper border.
    static inline __attribute__((always_inline)) void split(double x, int64_t n, int64_t* i0,
                                                            double* f) {
        // Samples lie in [0, n-1] up to rounding; truncation is floor there.
        int64_t i = x > 0 ? int64_t(x) : 0;
        const int64_t top = n > 1 ? n - 2 : 0;
        if (i > top) i = top;
        *i0 = i;
        const double frac = n > 1 ? x - double(i) : 0.0;
        *f = frac < 0 ? 0.0 : (frac > 1 ? 1.0 : frac);
    }

    const T* voxels_;
    const GradientField* gradients_;
    int64_t nx_, ny_, nz_;
    double scale_, offset_;
    bool map_after_ = false;
};

}  // namespace vvis
