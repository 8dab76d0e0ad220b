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
#include <cstring>
#include <string>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "core/memory.h"

#include "core/volume.h"

namespace vvis {

struct float3 {
    float x = 0, y = 0, z = 0;
};

// IEEE 754 binary16 ("half") for the gradient field's storage: round to nearest even,
// normals and subnormals exact both ways (infinities and NaN never occur there).
inline uint16_t float_to_half(float f) {
    uint32_t x = 0;
    std::memcpy(&x, &f, 4);
    const uint16_t sign = uint16_t((x >> 16) & 0x8000);
    x &= 0x7fffffff;
    if (x >= 0x477ff000) return uint16_t(sign | (x > 0x7f800000 ? 0x7e00 : 0x7c00));
    if (x < 0x38800000) {  // below 2^-14: a subnormal half, in units of 2^-24
        float a = 0;
        std::memcpy(&a, &x, 4);
        return uint16_t(sign | uint16_t(std::nearbyint(a * 16777216.0f)));
    }
    x += 0xfff + ((x >> 13) & 1);  // to nearest, ties to even
    return uint16_t(sign | uint16_t((x - (uint32_t(127 - 15) << 23)) >> 13));
}
inline float half_to_float(uint16_t h) {
    // The half's bits in a float's exponent and mantissa are the value times 2^-112, for
    // normals and subnormals alike: scale back (exact), then the sign.
    const uint32_t bits = uint32_t(h & 0x7fff) << 13;
    float f = 0;
    std::memcpy(&f, &bits, 4);
    f *= 5.192296858534828e33f;  // 2^112
    uint32_t out = 0;
    std::memcpy(&out, &f, 4);
    out |= uint32_t(h & 0x8000) << 16;
    std::memcpy(&f, &out, 4);
    return f;
}

// Four halves at once (half_to_float on four lanes, GCC/Clang vector extensions: SSE2 on
// x86-64 without -march flags).
typedef float Float4 __attribute__((vector_size(16)));
inline Float4 halves_to_floats(const uint16_t* h) {
#if defined(__SSE2__)
    // One 8-byte load, the halves widened to 32-bit lanes.
    const __m128i bits = _mm_unpacklo_epi16(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(h)),
                                            _mm_setzero_si128());
    const __m128i mag = _mm_slli_epi32(_mm_and_si128(bits, _mm_set1_epi32(0x7fff)), 13);
    const __m128i sign = _mm_slli_epi32(_mm_and_si128(bits, _mm_set1_epi32(0x8000)), 16);
    const __m128 f = _mm_mul_ps(_mm_castsi128_ps(mag), _mm_set1_ps(5.192296858534828e33f));
    return Float4(_mm_or_ps(f, _mm_castsi128_ps(sign)));
#else
    typedef uint32_t U4 __attribute__((vector_size(16)));
    uint16_t q[4];
    std::memcpy(q, h, sizeof q);
    const U4 bits = U4{q[0], q[1], q[2], q[3]};
    const U4 mag = (bits & 0x7fffu) << 13;
    Float4 f;
    std::memcpy(&f, &mag, sizeof f);
    f *= 5.192296858534828e33f;  // 2^112
    U4 out;
    std::memcpy(&out, &f, sizeof out);
    out |= (bits & 0x8000u) << 16;
    std::memcpy(&f, &out, sizeof f);
    return f;
#endif
}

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

// The gradient per voxel, 6 bytes each (it was 16: float components and length). Each
// component is stored as a half of g_a / unit[a], unit[a] = (the data's density range) /
// (spacing_a 2^13): the stencils' weights bound |g_a| spacing_a by 4.83 times the density
// range (fourth order's face stencil; central: 2), so the stored numbers lie within +-39 567
// (a half reaches 65 504) whatever the data type, spacing or range, and a half's 11
// significant bits give every component to within 2^-11 of itself (0.03 degrees of
// direction). The 2^13 keeps small gradients normal: a half's smallest normal is 7.5e-9 of
// the range per voxel, 1/2000 of one level of full-range 16-bit data. Lengths are those of
// the decoded components (length_of), so max_length, the bricks' ranges, the histograms and
// the renderers agree on every voxel; interpolated lengths can exceed max_length by a
// rounding, so the TF's gradient coordinate is clamped to 1 (segment_sample).
struct GradientField {
    Dims dims;
    GradientFilter filter = GradientFilter::Central;
    // Three halves per voxel in voxel order, and one more at the end, so that a renderer
    // may load four halves (a voxel and the next one's x) at any voxel.
    LargeVector<uint16_t> packed;
    float unit[3] = {1, 1, 1};  // world gradient of a stored 1.0, per axis
    float max_length = 0;       // largest |∇density| (0 for a constant volume)

    bool empty() const { return packed.empty(); }
    size_t count() const { return packed.empty() ? 0 : (packed.size() - 1) / 3; }
    size_t index(int64_t i, int64_t j, int64_t k) const {
        return size_t(i + dims.x * (j + dims.y * k));
    }
    // ∇density in 1/(world unit) of voxel idx (four halves read: the padding half at the
    // end makes that safe at the last voxel).
    float3 at(size_t idx) const {
        const Float4 g = halves_to_floats(packed.data() + 3 * idx);
        return {g[0] * unit[0], g[1] * unit[1], g[2] * unit[2]};
    }
    float3 at(int64_t i, int64_t j, int64_t k) const { return at(index(i, j, k)); }
    float length_at(size_t idx) const;
    float length_at(int64_t i, int64_t j, int64_t k) const { return length_at(index(i, j, k)); }
    // Bytes held (6 per voxel), for memory budgets.
    size_t byte_count() const { return packed.size() * sizeof(uint16_t); }
};

// |g| as every user of the field computes it (in double, rounded to float once).
inline float length_of(const float3& g) {
    const double x = g.x, y = g.y, z = g.z;
    return float(std::sqrt(x * x + y * y + z * z));
}
inline float GradientField::length_at(size_t idx) const {
    return length_of(at(idx));
}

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
