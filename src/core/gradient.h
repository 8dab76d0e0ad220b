// Gradient of density per voxel (DESIGN.md section 3, "Gradient length").
//
// GradientFilter::Central (the default): central differences in physical units,
// (d[i+1] - d[i-1]) / (2 sx); at the borders the second-order one-sided difference
// (-3 d[0] + 4 d[1] - d[2]) / (2 sx) (mirrored at the far border), first order on an axis of
// two voxels, and 0 along an axis with a single voxel.
// GradientFilter::FourthOrder: the five-point finite differences (Fornberg, "Generation of
// finite difference formulas on arbitrarily spaced grids", Math. Comp. 51, 1988, table 3),
// exact for polynomials of degree 4: (8 (d[i+1] - d[i-1]) - (d[i+2] - d[i-2])) / (12 sx)
// inside and (-3 d[0] - 10 d[1] + 18 d[2] - 6 d[3] + d[4]) / (12 sx) one voxel from a border;
// on the border the four-point (-11 d[0] + 18 d[1] - 9 d[2] + 2 d[3]) / (6 sx), exact for
// cubics (mirrored at the far border). An axis of fewer than five voxels falls back to the
// central stencils. Central differences pass a wave of k voxels per period with gain sin(w)/w,
// w = 2 pi / k (0.86 at 6.75 voxels, Marschner-Lobb's finest period on a 128^3 grid); the
// five-point formula (8 sin w - sin 2w) / (6 w) (0.98). On the border, where Marschner-Lobb's
// finest rings meet a face, the three-point one-sided difference errs by 27 % on that wave.
// The five-point one-sided stencil errs by 13 % but has a gain of 10.7 / sx at the Nyquist
// frequency (three-point: 4 / sx); the four-point one errs by 18 % at 6.7 / sx and rendered ML
// closer to the signal (reference on the grid at 256^2: 33.3 dB against 32.6). The price of
// the filter: a wider stencil, and noise near half the Nyquist frequency amplified up to 1.37x
// inside (central: at most 1x), more on the faces. Real scans cut by a face take their largest
// gradient length there already with central differences (bundled sample: 0.667, interior
// 0.462); fourth order raises it 1.14-1.55x (the sample and four volumes of ../shared/data),
// so the TF's
// gradient axis, normalised by it, moves with the filter. Density
// is the volume's density map (stored * density_scale + density_offset clamped to [0, 1]); NaN
// and infinite voxels count as density 0, so no NaN reaches the gradients. The differences are
// taken in double and stored as float. Computed in parallel over z-slabs; every voxel is computed
// on its own, so the result does not depend on the thread count.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/memory.h"

#include "core/volume.h"

namespace vvis {

struct float3 {
    float x = 0, y = 0, z = 0;
};
// compute_gradients writes every voxel's gradient: its buffer is not zero-filled first.
template <>
struct skip_default_init<float3> : std::true_type {};

enum class GradientFilter { Central, FourthOrder };

// "central", "fourth-order" (inline: the preferences and fuzz targets name filters without
// linking the gradient code).
inline const char* gradient_filter_name(GradientFilter f) {
    return f == GradientFilter::FourthOrder ? "fourth-order" : "central";
}
// The filter of that name; false for any other name.
inline bool parse_gradient_filter(const std::string& name, GradientFilter* out) {
    if (name != "central" && name != "fourth-order") return false;
    *out = name == "central" ? GradientFilter::Central : GradientFilter::FourthOrder;
    return true;
}
// The valid names, comma separated, for messages.
inline const char* gradient_filter_names() {
    return "central, fourth-order";
}

struct GradientField {
    Dims dims;
    GradientFilter filter = GradientFilter::Central;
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

GradientField compute_gradients(const Volume& vol, GradientFilter filter = GradientFilter::Central);

// The density map applied to one stored value, exactly as Volume::density: the same double
// arithmetic, clamped to [0, 1], NaN -> 0. Shared by the derived fields (gradients, bricks,
// histograms) so that they agree with Volume::density bit for bit.
template <class T>
inline double density_of(T stored, double scale, double offset) {
    const double v = double(stored);
    if (!std::isfinite(v)) return 0.0;  // NaN and +-Inf (as vvis info says: density 0)
    const double d = v * scale + offset;
    return d < 0 ? 0.0 : (d > 1 ? 1.0 : d);
}

}  // namespace vvis
