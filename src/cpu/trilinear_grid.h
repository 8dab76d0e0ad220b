// Trilinear reconstruction for the point-sampling ray caster (point_caster.h): the same
// reconstruction as GridSampler's linear mode (densities per the volume's map, the voxel
// gradients interpolated), with the work per sample cut down.
//
//  - Positions are 32.32 fixed point, evenly spaced along a ray between its first and last
//    sample, both clamped into the grid: no sample needs a floor or a clamp, the 8 corners
//    are integer offsets from one base index.
//  - 7 lerps in float (8- and 16-bit voxels: SSE2, one load per x pair); the cell is kept,
//    so a visible sample's gradient costs no second cell lookup.
//  - CellMask: one bit per cell, clear where no sample in the cell can reach a value (all
//    8 corners below it, with a margin for float rounding); built once per scene and TF.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

#include "core/gradient.h"
#include "core/volume.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

// Inlined whatever the compiler's budget says: the per-sample path is one loop.
#define VVIS_HOT inline __attribute__((always_inline))

namespace vvis {

// One bit per cell (by its lower corner): may a sample in it reach the threshold it was
// built for? (TrilinearGrid::cell_mask)
struct CellMask {
    // Words of 4 x 4 x 4 cells, x fastest inside and between them (the cells along a ray
    // and its neighbours share words).
    int64_t words_x = 0, words_xy = 0;
    std::vector<uint64_t> bits;
    bool may_reach(int64_t i, int64_t j, int64_t k) const {
        const uint64_t w = bits[size_t((i >> 2) + words_x * (j >> 2) + words_xy * (k >> 2))];
        return (w >> ((i & 3) | (j & 3) << 2 | (k & 3) << 4)) & 1;
    }
};

// A position in voxel coordinates, 32.32 fixed point per axis: stepping along a ray is an
// exact integer addition, so a position reached by k additions equals the one computed
// directly from k (skipping jumps, the run then steps).
struct FixedPoint {
    int64_t v[3] = {0, 0, 0};
};
constexpr double kFixedOne = 4294967296.0;  // 2^32

template <class T>
class TrilinearGrid {
  public:
    struct Cell {
        size_t base = 0;
        float fx = 0, fy = 0, fz = 0;
    };

    TrilinearGrid(const Volume& v, const GradientField* g)
        : voxels_(v.voxels<T>()),
          gradients_(g && !g->empty() ? g->packed.data() : nullptr),
          unit_{g ? g->unit[0] : 1.0f, g ? g->unit[1] : 1.0f, g ? g->unit[2] : 1.0f, 0.0f},
          scale_(v.density_scale()),
          offset_(v.density_offset()) {
        const int64_t* n = n_;
        n_[0] = v.dims().x, n_[1] = v.dims().y, n_[2] = v.dims().z;
        const int64_t stride[3] = {1, n[0], n[0] * n[1]};
        for (int a = 0; a < 3; ++a) {
            // Just below n-1, so the lower corner is at most n-2 and the upper one exists.
            fixed_max_[a] = n[a] > 1 ? ((n[a] - 1) << 32) - 1 : 0;
            stride_[a] = size_t(stride[a]);
            step_[a] = n[a] > 1 ? size_t(stride[a]) : 0;  // one voxel: both corners coincide
        }
        // As GridSampler: mapping after interpolating equals interpolating mapped values
        // when every stored value maps into [0, 1].
        map_after_ = !std::is_floating_point_v<T> && v.value_min() >= v.density_low() &&
                     v.value_max() <= v.density_high();
    }

    bool has_gradients() const { return gradients_ != nullptr; }

    // The positions of a ray's fronts 0..count-1, from the first and last in voxel
    // coordinates: both clamped into the grid, the rest evenly between them (truncated
    // division keeps every one of them inside), so no sample needs clamping.
    void fixed_ray(const double first[3], const double last[3], int64_t count, FixedPoint* start,
                   FixedPoint* delta) const {
        for (int a = 0; a < 3; ++a) {
            const auto fix = [&](double x) {
                const double f = std::min(std::max(x * kFixedOne, 0.0), double(fixed_max_[a]));
                return int64_t(f);
            };
            const int64_t x0 = fix(first[a]), x1 = fix(last[a]);
            start->v[a] = x0;
            // (x1 - x0) / (count - 1) truncated, by a double division (an integer one costs
            // several times more) corrected by one where it rounded up.
            int64_t dx = count > 1 ? int64_t(double(x1 - x0) / double(count - 1)) : 0;
            const int64_t span = x1 - x0 < 0 ? x0 - x1 : x1 - x0;
            if ((dx < 0 ? -dx : dx) * (count - 1) > span) dx += dx < 0 ? 1 : -1;
            delta->v[a] = dx;
        }
    }
    // The voxel (lower cell corner) of a fixed-point position on one axis.
    static int64_t voxel(const FixedPoint& p, int a) { return p.v[a] >> 32; }

    // The cell of a fixed-point position from fixed_ray: its lower corner (voxel)...
    VVIS_HOT size_t base(int64_t i, int64_t j, int64_t k) const {
        return size_t(i) * stride_[0] + size_t(j) * stride_[1] + size_t(k) * stride_[2];
    }
    // ... and the position within it.
    VVIS_HOT void locate(const FixedPoint& q, size_t base, Cell* c) const {
        constexpr float inv = float(1.0 / kFixedOne);
        c->base = base;
        c->fx = float(q.v[0] & 0xffffffff) * inv;
        c->fy = float(q.v[1] & 0xffffffff) * inv;
        c->fz = float(q.v[2] & 0xffffffff) * inv;
    }

    // The interpolated value in a cell, in the space the grid interpolates in (stored
    // values when they all map into [0, 1], else densities); density() maps it.
    VVIS_HOT float value(const Cell& c) const {
        const size_t sx = step_[0], sy = step_[1], sz = step_[2];
        const T* p = voxels_ + c.base;
#if defined(__SSE2__)
        if constexpr (std::is_same_v<T, uint8_t> || std::is_same_v<T, uint16_t>) {
            if (map_after_ && sx == 1) return lerp_pairs(p, sy, sz, c);
        }
#endif
        const auto m = [&](size_t o) { return corner_value(p + o); };
        return lerp3(m(0), m(sx), m(sy), m(sx + sy), m(sz), m(sx + sz), m(sy + sz), m(sx + sy + sz),
                     c);
    }

    // Which cells may hold a sample whose value() reaches `threshold`: those whose largest
    // corner does, up to a margin that covers the rounding of the lerps.
    CellMask cell_mask(float threshold) const {
        const int64_t nx = n_[0], ny = n_[1], nz = n_[2];
        const int64_t wx = (nx + 3) / 4, wy = (ny + 3) / 4, wz = (nz + 3) / 4;
        CellMask mask;
        mask.words_x = wx;
        mask.words_xy = wx * wy;
        mask.bits.assign(size_t(wx * wy * wz), ~uint64_t(0));  // cells past the top: never asked
        const int64_t cx = top(0) + 1, cy = top(1) + 1, cz = top(2) + 1;  // cells per axis
        // Per slab of 4 cell layers (one layer of words): the largest of each cell's 2 x 2
        // voxels in a slice, then of two slices.
        tbb::parallel_for(tbb::blocked_range<int64_t>(0, wz), [&](const auto& r) {
            std::vector<float> lower(size_t(cx * cy)), upper(size_t(cx * cy));
            const auto plane = [&](int64_t k, std::vector<float>& out) {
                const T* s = voxels_ + size_t(k) * stride_[2];
                for (int64_t j = 0; j < cy; ++j)
                    for (int64_t i = 0; i < cx; ++i) {
                        const T* p = s + size_t(i) * stride_[0] + size_t(j) * stride_[1];
                        out[size_t(i + cx * j)] =
                            std::max(std::max(corner_value(p), corner_value(p + step_[0])),
                                     std::max(corner_value(p + step_[1]),
                                              corner_value(p + step_[0] + step_[1])));
                    }
            };
            for (int64_t bz = r.begin(); bz != r.end(); ++bz) {
                const int64_t k0 = bz * 4, k1 = std::min(cz, k0 + 4);
                if (k0 < k1) plane(k0, lower);
                for (int64_t k = k0; k < k1; ++k) {
                    plane(k + (step_[2] ? 1 : 0), upper);
                    for (int64_t j = 0; j < cy; ++j)
                        for (int64_t i = 0; i < cx; ++i) {
                            const float m =
                                std::max(lower[size_t(i + cx * j)], upper[size_t(i + cx * j)]);
                            if (m + 1e-5f * (std::fabs(m) + 1) < threshold)
                                mask.bits[size_t((i >> 2) + wx * ((j >> 2) + wy * bz))] &=
                                    ~(uint64_t(1) << ((i & 3) | (j & 3) << 2 | (k & 3) << 4));
                        }
                    std::swap(lower, upper);
                }
            }
        });
        return mask;
    }

    float density(float value) const {
        if (!map_after_) return value;
        return float(std::min(std::max(double(value) * scale_ + offset_, 0.0), 1.0));
    }
    // A value below which every sample's density is below `density` (with a margin for
    // rounding); -infinity when there is none.
    float value_below(double density) const {
        if (!map_after_) return float(density - 1e-6);
        if (!(scale_ > 0)) return -std::numeric_limits<float>::infinity();
        const double v = (density - offset_) / scale_;
        return float(v - std::fabs(v) * 1e-6 - 1e-6);
    }

    // The interpolated voxel gradient in the cell of a density() call (has_gradients()):
    // the three components side by side in one 4-float vector (GCC/Clang vector
    // extension, SSE on x86-64 without -march flags).
    VVIS_HOT float3 gradient(const Cell& c) const {
        const size_t sx = step_[0], sy = step_[1], sz = step_[2];
        // Four halves from each corner (the field's three, and the next voxel's x, unused:
        // the field has one half more at its end), decoded and scaled to world units.
        const uint16_t* p = gradients_ + 3 * c.base;
        const size_t hx = 3 * sx, hy = 3 * sy, hz = 3 * sz;
        const V4 x = splat(c.fx), y = splat(c.fy), z = splat(c.fz);
        const V4 g00 = lerp(load(p), load(p + hx), x),
                 g10 = lerp(load(p + hy), load(p + hx + hy), x),
                 g01 = lerp(load(p + hz), load(p + hx + hz), x),
                 g11 = lerp(load(p + hy + hz), load(p + hx + hy + hz), x);
        const V4 g = lerp(lerp(g00, g10, y), lerp(g01, g11, y), z) * unit_;
        return {g[0], g[1], g[2]};
    }

  private:
    typedef float V4 __attribute__((vector_size(16)));
    static VVIS_HOT V4 load(const uint16_t* h) {
        return halves_to_floats(h);
    }
    static V4 splat(float f) {
        return V4{f, f, f, f};
    }
    static V4 lerp(V4 a, V4 b, V4 t) {
        return a + t * (b - a);
    }

    // One corner in the space value() interpolates in.
    VVIS_HOT float corner_value(const T* p) const {
        return map_after_ ? float(*p) : float(density_of(*p, scale_, offset_));
    }
    // The largest lower-corner index on an axis.
    int64_t top(int a) const {
        return n_[a] > 1 ? n_[a] - 2 : 0;
    }

#if defined(__SSE2__)
    // lerp3 of 8- or 16-bit voxels in SSE2 (every x86-64 has it): the x pairs of the cell's
    // four rows are adjacent in memory, one load each; the same operations in the same
    // order as lerp3, so the same result.
    static VVIS_HOT float lerp_pairs(const T* p, size_t sy, size_t sz, const Cell& c) {
        __m128i a, b;
        if constexpr (sizeof(T) == 1) {
            uint16_t r[4];
            std::memcpy(&r[0], p, 2);
            std::memcpy(&r[1], p + sy, 2);
            std::memcpy(&r[2], p + sz, 2);
            std::memcpy(&r[3], p + sy + sz, 2);
            __m128i v = _mm_cvtsi32_si128(int(uint32_t(r[0]) | uint32_t(r[1]) << 16));
            v = _mm_insert_epi16(v, r[2], 2);
            v = _mm_insert_epi16(v, r[3], 3);
            v = _mm_unpacklo_epi8(v, _mm_setzero_si128());  // row j in 32-bit lane j
            a = _mm_and_si128(v, _mm_set1_epi32(0xffff));
            b = _mm_srli_epi32(v, 16);
        } else {
            uint32_t r[4];
            std::memcpy(&r[0], p, 4);
            std::memcpy(&r[1], p + sy, 4);
            std::memcpy(&r[2], p + sz, 4);
            std::memcpy(&r[3], p + sy + sz, 4);
            const __m128i v = _mm_set_epi32(int(r[3]), int(r[2]), int(r[1]), int(r[0]));
            a = _mm_and_si128(v, _mm_set1_epi32(0xffff));
            b = _mm_srli_epi32(v, 16);
        }
        const __m128 lo = _mm_cvtepi32_ps(a), hi = _mm_cvtepi32_ps(b);
        // [c00, c10, c01, c11] as lerp3 names them, then the y and z lerps.
        const __m128 x = _mm_add_ps(lo, _mm_mul_ps(_mm_set1_ps(c.fx), _mm_sub_ps(hi, lo)));
        const __m128 s = _mm_shuffle_ps(x, x, _MM_SHUFFLE(3, 1, 2, 0));  // c00 c01 c10 c11
        const __m128 h = _mm_movehl_ps(s, s);                            // c10 c11
        const __m128 y = _mm_add_ps(s, _mm_mul_ps(_mm_set1_ps(c.fy), _mm_sub_ps(h, s)));
        const float e0 = _mm_cvtss_f32(y), e1 = _mm_cvtss_f32(_mm_shuffle_ps(y, y, 1));
        return e0 + c.fz * (e1 - e0);
    }
#endif
    static float lerp(float a, float b, float t) {
        return a + t * (b - a);
    }
    static float lerp3(float c000, float c100, float c010, float c110, float c001, float c101,
                       float c011, float c111, const Cell& c) {
        const float c00 = lerp(c000, c100, c.fx), c10 = lerp(c010, c110, c.fx),
                    c01 = lerp(c001, c101, c.fx), c11 = lerp(c011, c111, c.fx);
        return lerp(lerp(c00, c10, c.fy), lerp(c01, c11, c.fy), c.fz);
    }

    const T* voxels_;
    const uint16_t* gradients_;
    V4 unit_;  // the field's units, per axis (gradient.h)
    double scale_, offset_;
    int64_t n_[3] = {1, 1, 1};
    int64_t fixed_max_[3] = {0, 0, 0};
    size_t stride_[3] = {1, 1, 1}, step_[3] = {0, 0, 0};
    bool map_after_ = false;
};

}  // namespace vvis
