// The shear-warp composite's per-view materials and per-sample shading (shearwarp.cpp's
// [tables] and the kernels it inlines): internal to the shear-warp renderer, split out so
// that shearwarp.cpp stays readable. Everything here is inline, in namespace
// vvis::sw_composite.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <vector>

#include "classify/material_table.h"
#include "classify/optics.h"
#include "cpu/shearwarp_rle.h"
#include "cpu/shearwarp_warp.h"

namespace vvis {
namespace sw_composite {

// ---- [tables] ----
// Per TF and min-opacity (the renderer keeps it with the encodings): the relevant cells of
// the material table and their distinct materials, so that a view's tables cost what the TF
// has, not what the table has. A TF of a few boxes over density x gradient is 65536 cells
// (8-bit data) and a handful of materials: tables per cell took ~1.8 ms of each 3 ms frame of the
// bundled sample under such a TF.
struct SwMaterials {
    std::vector<uint32_t> id;      // per cell: 0 not relevant, else 1 + its index in distinct
    std::vector<uint8_t> visible;  // per cell: id != 0 (the composite's branchless test)
    std::vector<Material> distinct;
};

inline SwMaterials sw_materials(const MaterialTable& table, const SwRelevance& relevance) {
    SwMaterials m;
    const size_t cells = size_t(table.density_bins()) * size_t(table.gradient_bins());
    m.id.assign(cells, 0);
    m.visible.assign(cells, 0);
    // Materials as their bits (exact equality; a -0 beside a 0 merely stays apart).
    typedef std::array<uint32_t, 11> Key;
    static_assert(sizeof(Material) == 11 * sizeof(float), "the key holds every field");
    const auto key = [](const Material& x) {
        const float f[11] = {x.tau,        x.emission.r, x.emission.g, x.emission.b,
                             x.diffuse.r,  x.diffuse.g,  x.diffuse.b,  x.specular.r,
                             x.specular.g, x.specular.b, x.glossiness};
        Key k;
        std::memcpy(k.data(), f, sizeof f);
        return k;
    };
    std::map<Key, uint32_t> seen;
    Key last{};
    uint32_t last_id = 0;
    for (int g = 0; g < table.gradient_bins(); ++g) {
        for (int d = 0; d < table.density_bins(); ++d) {
            if (!relevance.relevant(d, g)) continue;  // transparent (or below min_opacity)
            const Material& x = table.at_bins(d, g);
            const Key k = key(x);
            if (last_id == 0 || k != last) {  // neighbouring cells mostly share one
                const auto it = seen.emplace(k, uint32_t(m.distinct.size() + 1));
                if (it.second) m.distinct.push_back(x);
                last = k, last_id = it.first->second;
            }
            const size_t cell = size_t(g) * size_t(table.density_bins()) + size_t(d);
            m.id[cell] = last_id;
            m.visible[cell] = 1;
        }
    }
    return m;
}

// Per view, for this view's sample distance: opacity and the material's source terms
// multiplied by the emission weight (1 - exp(-tau delta)) / tau, so that
// e + d |n.l| + s P(|n.h|) (shade(), P = specular_power) is the premultiplied colour of the
// segment (optics.h). P is tabulated per view for each glossiness in use (1024 intervals,
// linear between them: error < 1e-4 for exponents up to 100), so a sample costs no pow.
struct ViewMaterial {
    float alpha = 0;
    float ext = 0;  // tau delta: opacity of a fraction phi of the slab 1 - exp(-ext phi)
    float e[3] = {0, 0, 0}, d[3] = {0, 0, 0}, s[3] = {0, 0, 0};
    int spec = -1;  // specular table, -1: no specular term
    bool lit = false;
};

constexpr int kSpecularIntervals = 1024;

// Indexed by SwMaterials::id (0: none).
struct ViewTables {
    std::vector<ViewMaterial> materials;
    std::vector<ViewMaterial> half;  // the same for delta / 2 (the first and last slice)
    std::vector<float> specular;     // (kSpecularIntervals + 1) per glossiness
};

inline ViewTables view_tables(const SwMaterials& materials, double delta) {
    ViewTables t;
    t.materials.resize(materials.distinct.size() + 1);
    t.half.resize(t.materials.size());
    std::vector<float> glossiness;
    for (size_t i = 0; i < materials.distinct.size(); ++i) {
        const Material& m = materials.distinct[i];
        ViewMaterial& vm = t.materials[i + 1];
        const float w = float(segment_emission_weight(m.tau, delta));
        const Rgb* terms[3] = {&m.emission, &m.diffuse, &m.specular};
        float* out[3] = {vm.e, vm.d, vm.s};
        for (int k = 0; k < 3; ++k)
            out[k][0] = terms[k]->r * w, out[k][1] = terms[k]->g * w, out[k][2] = terms[k]->b * w;
        vm.alpha = float(segment_alpha(m.tau, delta));
        vm.ext = float(m.tau * delta);
        vm.lit = m.needs_lighting();
        if (!(m.specular == Rgb{})) {
            const auto it = std::find(glossiness.begin(), glossiness.end(), m.glossiness);
            vm.spec = int(it - glossiness.begin());
            if (it == glossiness.end()) {
                glossiness.push_back(m.glossiness);
                for (int k = 0; k <= kSpecularIntervals; ++k)
                    t.specular.push_back(
                        specular_power(float(k) / kSpecularIntervals, m.glossiness));
            }
        }
        // Half the sample distance: the same material with its opacity and source terms for
        // delta / 2.
        ViewMaterial& hm = t.half[i + 1];
        hm = vm;
        const float hw = float(segment_emission_weight(m.tau, 0.5 * delta));
        float* half_out[3] = {hm.e, hm.d, hm.s};
        for (int k = 0; k < 3; ++k)
            half_out[k][0] = terms[k]->r * hw, half_out[k][1] = terms[k]->g * hw,
            half_out[k][2] = terms[k]->b * hw;
        hm.alpha = float(segment_alpha(m.tau, 0.5 * delta));
        hm.ext = float(m.tau * 0.5 * delta);
    }
    return t;
}

// ---- [composite] ----
struct CompositeContext {
    const ShearWarpEncoding* encoding;
    const MaterialTable* table;
    const ViewMaterial* materials;       // by SwMaterials::id
    const ViewMaterial* half_materials;  // for half a sample distance (first and last slice)
    const uint32_t* material_id;         // per material-table cell (SwMaterials::id)
    const uint8_t* visible;              // per material-table cell
    const float* specular;
    SwFactor factor;
    float light[3];
    float threshold;
    bool by_gradient;
};

struct ScanlineCounts {
    int64_t samples = 0, terminated = 0;
};

// Links over the scanline: next[x] is x for an open pixel, else a pixel further right
// that is nearer to the next open one (path compression, Lacroute & Levoy section 4.2).
inline int next_open(int* next, int x) {
    int root = x;
    while (next[root] != root) root = next[root];
    while (next[x] != root) {
        const int n = next[x];
        next[x] = root;
        x = n;
    }
    return root;
}

// The material-table cell of a sample (sw_material_index): density in [0, 1], gg the squared
// quantised gradient (g / max * 32767).
inline int material_index(const CompositeContext& c, float density, float gg) {
    return sw_material_index(*c.table, c.by_gradient, density, gg);
}

// |n.l| of a sample's quantised gradient g (n = -g / |g|: the sign does not matter, the
// lighting is two-sided), or -1 for a zero gradient (unlit).
inline float n_dot_l(const CompositeContext& c, float gx, float gy, float gz) {
    const float gg = gx * gx + gy * gy + gz * gz;
    return gg > 0 ? std::fabs(gx * c.light[0] + gy * c.light[1] + gz * c.light[2]) / std::sqrt(gg)
                  : -1.0f;
}

// Composites a sample of a visible material vm, lit with ndl from n_dot_l() (ignored where vm
// is unlit), behind what pixel p holds; true once the pixel is opaque.
inline bool composite_lit(const CompositeContext& c, const ViewMaterial& vm, float ndl, float* p) {
    float n_dot_l = 0, spec = 0;
    if (vm.lit && ndl >= 0) {
        n_dot_l = ndl;
        if (vm.spec >= 0) {  // headlight: h = l
            const float x = std::min(n_dot_l, 1.0f) * kSpecularIntervals;
            const int k = std::min(int(x), kSpecularIntervals - 1);
            const float* P = c.specular + size_t(vm.spec) * (kSpecularIntervals + 1) + k;
            spec = P[0] + (x - float(k)) * (P[1] - P[0]);
        }
    }
    const float t = 1 - p[3];
    p[0] += t * (vm.e[0] + vm.d[0] * n_dot_l + vm.s[0] * spec);
    p[1] += t * (vm.e[1] + vm.d[1] * n_dot_l + vm.s[1] * spec);
    p[2] += t * (vm.e[2] + vm.d[2] * n_dot_l + vm.s[2] * spec);
    p[3] += t * vm.alpha;
    return p[3] >= c.threshold;
}

// Calls sample(run, x) for every open pixel x in [x_first, x_hi] (x_first open) that a run of the
// row [kb, ke) reaches: the pixels whose sample position u = x / scale + cu lies in the run's cells
// [a - offset, a + len - offset) (offset 0 for cells, 1/2 for voxels), that is x in [scale a +
// first, scale (a + len) + first) with first = ceil(-scale (offset + cu)) (the run's start and end
// are integers, so one ceil per slice serves every run). The walk follows the open pixels
// (next_open) and skips runs that end before the next open pixel with an integer test, so runs
// hidden behind opaque pixels cost almost nothing (Lacroute & Levoy 1994, section 4.2: the image
// and the volume are traversed together).
template <class Sample>
inline void walk_runs(const SwSlice& slice, int kb, int ke, int scale, int first, int x_first,
                      int x_hi, int* next, Sample&& sample) {
    int x = x_first;
    for (int k = kb; k < ke && x <= x_hi;) {
        const SwRun& run = slice.runs[size_t(k)];
        const int a = run.start, len = run.length;
        const int xb = std::min(x_hi, scale * (a + len) + first - 1);
        if (xb < x) {
            ++k;
            continue;
        }
        const int xa = scale * a + first;
        if (xa > x) {
            x = next_open(next, xa);
            continue;
        }
        for (; x <= xb; x = next_open(next, x + 1)) sample(run, x);
        ++k;
    }
}

// A sample's (density, g[0], g[1], g[2]) as floats (GCC/Clang vector extensions: SSE).
typedef float v4f __attribute__((vector_size(16)));
typedef int32_t v4i __attribute__((vector_size(16)));
typedef int16_t v4s __attribute__((vector_size(8)));
inline v4f lanes(const SwSample& s) {
    v4s raw;
    std::memcpy(&raw, &s, sizeof raw);
    v4i wide = __builtin_convertvector(raw, v4i);
    wide &= v4i{0xffff, -1, -1, -1};  // the density is unsigned
    return __builtin_convertvector(wide, v4f);
}

// A visible sample of a scanline's row, between the two passes of composite_step.
struct Pending {
    v4f g;  // lanes 1..3: the (interpolated) quantised gradient
    int x, material;
};

// ndl[i] = n_dot_l() of pending[i].g for i < n, four samples at a time on vectors (IEEE
// square root and division: the same values as n_dot_l() one by one). A scalar square root
// and division per sample were the longest chain from a sample's taps to its pixel.
inline void n_dot_l_rows(const CompositeContext& c, const Pending* pending, int n, float* ndl) {
    const v4f l0 = {c.light[0], c.light[0], c.light[0], c.light[0]},
              l1 = {c.light[1], c.light[1], c.light[1], c.light[1]},
              l2 = {c.light[2], c.light[2], c.light[2], c.light[2]};
    const v4f zero = {0, 0, 0, 0}, none = {-1, -1, -1, -1};
    int i = 0;
    for (; i + 4 <= n; i += 4) {
        const v4f a = pending[i].g, b = pending[i + 1].g, d = pending[i + 2].g,
                  e = pending[i + 3].g;
        // Lanes 1, 2, 3 of the four samples as three 4-vectors.
        const v4f ab12 = __builtin_shufflevector(a, b, 1, 5, 2, 6),
                  de12 = __builtin_shufflevector(d, e, 1, 5, 2, 6),
                  ab3 = __builtin_shufflevector(a, b, 3, 7, 3, 7),
                  de3 = __builtin_shufflevector(d, e, 3, 7, 3, 7);
        const v4f gx = __builtin_shufflevector(ab12, de12, 0, 1, 4, 5),
                  gy = __builtin_shufflevector(ab12, de12, 2, 3, 6, 7),
                  gz = __builtin_shufflevector(ab3, de3, 0, 1, 4, 5);
        const v4f gg = gx * gx + gy * gy + gz * gz;
        const v4f dot = gx * l0 + gy * l1 + gz * l2;
        v4i bits;
        std::memcpy(&bits, &dot, sizeof bits);
        bits &= v4i{0x7fffffff, 0x7fffffff, 0x7fffffff, 0x7fffffff};  // fabs
        v4f magnitude;
        std::memcpy(&magnitude, &bits, sizeof magnitude);
#if defined(__SSE__)
        const v4f length = __builtin_ia32_sqrtps(gg);
#else
        const v4f length = {std::sqrt(gg[0]), std::sqrt(gg[1]), std::sqrt(gg[2]), std::sqrt(gg[3])};
#endif
        const v4f r = gg > zero ? magnitude / length : none;
        std::memcpy(ndl + i, &r, sizeof r);
    }
    for (; i < n; ++i) ndl[i] = n_dot_l(c, pending[i].g[1], pending[i].g[2], pending[i].g[3]);
}

}  // namespace sw_composite
}  // namespace vvis
