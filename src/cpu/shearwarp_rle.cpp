// Building the shear-warp run-length encodings (shearwarp_rle.h).
//
// Index: [relevance] the material table's relevant cells; [keep] which cells (or voxels) of
// a row are kept: from bins (BinKeep, GatherKeep) or straight from 8/16-bit values
// (ValueKeep); [passes] runs (pass 1) and samples (pass 2) of slices side by side; [build]
// an axis' encoding. Samples are quantised as shearwarp_quantise.h says; the voxel field is
// built in shearwarp_voxels.cpp.
#include "cpu/shearwarp_rle.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>

#include "classify/optics.h"
#include "core/cpu_dispatch.h"
#include "core/progress.h"
#include "cpu/shearwarp_quantise.h"

namespace vvis {

// ---- [relevance] ----
SwRelevance::SwRelevance(const MaterialTable& table, double sx, double min_opacity)
    : nd_(table.density_bins()), ng_(table.gradient_bins()) {
    cell_.assign(size_t(nd_) * size_t(ng_), 0);
    sat_.assign(size_t(nd_ + 1) * size_t(ng_ + 1), 0);
    for (int g = 0; g < ng_; ++g) {
        for (int d = 0; d < nd_; ++d) {
            const Material& m = table.at_bins(d, g);
            bool keep = !m.transparent();
            if (keep && min_opacity > 0) keep = segment_alpha(m.tau, sx) >= min_opacity;
            cell_[size_t(g) * size_t(nd_) + size_t(d)] = keep;
        }
    }
    const size_t stride = size_t(nd_ + 1);
    for (int g = 0; g < ng_; ++g)
        for (int d = 0; d < nd_; ++d)
            sat_[size_t(g + 1) * stride + size_t(d + 1)] =
                int32_t(cell_[size_t(g) * size_t(nd_) + size_t(d)]) +
                sat_[size_t(g) * stride + size_t(d + 1)] +
                sat_[size_t(g + 1) * stride + size_t(d)] - sat_[size_t(g) * stride + size_t(d)];
}

size_t ShearWarpEncoding::byte_count() const {
    size_t n = samples.size() * sizeof(SwSample);
    for (const SwSlice& s : slices)
        n += s.row_begin.size() * sizeof(int32_t) + s.runs.size() * sizeof(SwRun);
    return n;
}

namespace {

using sw_quantise::density_lut;
using sw_quantise::DensityLut;
using sw_quantise::lut_key;
using sw_quantise::Quantiser;

// ---- [keep] ----
// Two rows (v and v + 1, at v % 2 and (v + 1) % 2) of one slice's material-table bins on the
// padded (nu+1) x (nv+1) grid (pass 1), with the scratch of plan_slices. Gradient bins only
// where the TF has them.
struct Plane {
    std::vector<uint16_t> density_bin, gradient_bin;
    std::vector<uint8_t> keep;  // scratch of plan_slices
    std::vector<SwRun> runs;    // scratch of plan_slices
};

// Rows [v_begin, v_end] of a slice's bins (pass 1; the two-row plane is sized at row 0), each
// at row v % 2 of the plane: the density bin through the LUT where there is one, else from
// the quantised density; gradient bins, where the TF has them, from the quantised gradient.
// Both from the voxel field where there is one, or straight from its bin field (SwBins, TFs
// with gradient bins only): the same values.
template <class T>
inline void gather_rows(const Volume& volume, const MaterialTable& table,
                        const Quantiser<T>& quantiser, const SwSample* field, const uint16_t* bins,
                        const ShearWarpEncoding& e, int64_t w, int v_begin, int v_end,
                        Plane* plane) {
    const Dims d = volume.dims();
    const int64_t stride[3] = {1, d.x, d.x * d.y};
    const bool by_gradient = table.gradient_bins() > 1;
    const bool lut = !quantiser.lut->bin.empty();
    const size_t row = size_t(e.nu + 1);
    if (v_begin == 0) {
        plane->density_bin.resize(2 * row);
        if (by_gradient) plane->gradient_bin.resize(plane->density_bin.size());
    }
    for (int64_t v = v_begin; v <= v_end; ++v) {
        const int64_t vc = std::min<int64_t>(v, e.nv - 1);
        const size_t base = size_t(w * stride[e.axis] + vc * stride[e.axis_v]);
        const size_t su = size_t(stride[e.axis_u]);
        for (int64_t u = 0; u <= e.nu; ++u) {
            const size_t idx = base + size_t(std::min<int64_t>(u, e.nu - 1)) * su;
            const size_t at = size_t(v % 2) * row + size_t(u);
            if (lut && !by_gradient) {  // (ValueKeep's case, where its bins are not monotonic)
                plane->density_bin[at] = quantiser.lut->bin[lut_key(quantiser.voxels[idx])];
                continue;
            }
            if (bins) {  // (with gradient bins only) the bin field's, the same values
                plane->density_bin[at] = bins[2 * idx];
                plane->gradient_bin[at] = bins[2 * idx + 1];
                continue;
            }
            SwSample s{};
            if (field)
                s = field[idx];
            else if (by_gradient)
                s = quantiser.at(idx);
            else
                s.density = quantiser.density(idx);
            plane->density_bin[at] =
                sw_quantise::density_bin_of(table, *quantiser.lut, quantiser.voxels[idx], s);
            if (!by_gradient) continue;  // gradient bins all 0: not stored
            plane->gradient_bin[at] = sw_quantise::gradient_bin_of(table, s);
        }
    }
}

// ValueKeep's tables per stored value (lut_key), for 8- and 16-bit data under a TF without
// gradient bins whose density bin is non-decreasing in the stored value; empty otherwise.
struct ValueTables {
    std::vector<uint16_t> bin, first_relevant;
    std::vector<uint8_t> relevant;
    // A cell can only be kept if its largest value is >= t0 and its smallest <= lmax (the
    // values where the first relevant bin starts and past which none follows); any_kept:
    // some cell can be kept at all.
    int64_t t0 = 0, lmax = -1;
    bool any_kept = false;
};

template <class T>
ValueTables value_tables(const DensityLut& lut, const SwRelevance& relevance,
                         const MaterialTable& table, bool by_gradient) {
    ValueTables t;
    if constexpr (std::is_integral_v<T> && sizeof(T) <= 2) {
        if (by_gradient || lut.bin.empty()) return t;
        const size_t n = lut.bin.size();
        // The stored values in increasing order (signed: from the most negative).
        int last = -1;
        for (size_t k = 0; k < n; ++k) {
            const T value = T(std::is_signed_v<T> ? int64_t(k) - int64_t(n / 2) : int64_t(k));
            const int b = lut.bin[lut_key(value)];
            if (b < last) return t;  // not monotonic: BinKeep's bins instead
            last = b;
        }
        const int nd = table.density_bins();
        std::vector<uint16_t> next(size_t(nd) + 1, uint16_t(nd));  // first relevant bin >= d
        for (int db = nd - 1; db >= 0; --db)
            next[size_t(db)] = relevance.relevant(db, 0) ? uint16_t(db) : next[size_t(db) + 1];
        t.bin = lut.bin;
        t.first_relevant.resize(n);
        t.relevant.resize(n);
        for (size_t k = 0; k < n; ++k) {
            t.first_relevant[k] = next[lut.bin[k]];
            t.relevant[k] = relevance.relevant(lut.bin[k], 0);
        }
        // keep = first_relevant[lo] <= bin[hi] < nd needs bin[hi] >= first_relevant[lowest
        // value] (first_relevant is non-decreasing) and first_relevant[lo] < nd.
        const auto value_at = [&](size_t k) {
            return std::is_signed_v<T> ? int64_t(k) - int64_t(n / 2) : int64_t(k);
        };
        const int f0 = t.first_relevant[lut_key(T(value_at(0)))];
        for (size_t k = 0; k < n; ++k) {
            const T value = T(value_at(k));
            if (!t.any_kept && t.bin[lut_key(value)] >= f0 && f0 < nd) {
                t.t0 = value_at(k);
                t.any_kept = true;
            }
            if (t.first_relevant[lut_key(value)] < nd) t.lmax = value_at(k);
        }
    }
    return t;
}

// (min, max) of two 8- or 16-bit values or bins (a - b cannot overflow) by arithmetic: for
// std::min/max on these GCC emits branches, which the data make unpredictable (pass 1 of
// the bundled sample: 6.8 -> 4.9 ms with this).
inline void order(int a, int b, int* lo, int* hi) {
    const int d = (a - b) & ((a - b) >> 31);  // min(a - b, 0)
    *lo = b + d, *hi = a - d;
}
inline int lower(int a, int b) {
    int lo, hi;
    order(a, b, &lo, &hi);
    return lo;
}
inline int upper(int a, int b) {
    int lo, hi;
    order(a, b, &lo, &hi);
    return hi;
}

// The kept cells (or voxels) of row v from the slice's bins (Plane, gather_rows).
struct BinKeep {
    const ShearWarpEncoding& e;
    const SwRelevance& relevance;
    bool by_gradient;
    const Plane& p;
    // keep as restrict: a uint8_t store may alias anything, and every store would reload
    // the relevance table's pointer and size (as in the warp's fast flags, shearwarp_warp.cpp).
    void operator()(int v, uint8_t* __restrict keep) const {
        const size_t row = size_t(e.nu + 1);
        const int cols = e.nu;
        const size_t r0 = size_t(v % 2) * row, r1 = size_t((v + 1) % 2) * row;
        const uint16_t *d_0 = p.density_bin.data() + r0, *d_1 = p.density_bin.data() + r1;
        if (e.linear && by_gradient) {
            const uint16_t *g_0 = p.gradient_bin.data() + r0, *g_1 = p.gradient_bin.data() + r1;
            // Cell u spans columns u and u + 1: each column's (min, max) bins are taken once.
            int lo, hi;
            order(d_0[0], d_1[0], &lo, &hi);
            int g = upper(g_0[0], g_1[0]);
            for (int u = 0; u < cols; ++u) {
                int lo1, hi1;
                order(d_0[u + 1], d_1[u + 1], &lo1, &hi1);
                const int g1 = upper(g_0[u + 1], g_1[u + 1]);
                // The interpolated gradient can be shorter than every corner's: bins from 0.
                keep[u] = relevance.any_from_zero(lower(lo, lo1), upper(hi, hi1), upper(g, g1));
                lo = lo1, hi = hi1, g = g1;
            }
        } else if (e.linear) {
            int lo, hi;
            order(d_0[0], d_1[0], &lo, &hi);
            for (int u = 0; u < cols; ++u) {
                int lo1, hi1;
                order(d_0[u + 1], d_1[u + 1], &lo1, &hi1);
                keep[u] = relevance.any_from_zero(lower(lo, lo1), upper(hi, hi1), 0);
                lo = lo1, hi = hi1;
            }
        } else {
            const uint16_t* g_0 = by_gradient ? p.gradient_bin.data() + r0 : nullptr;
            for (int u = 0; u < cols; ++u) keep[u] = relevance.relevant(d_0[u], g_0 ? g_0[u] : 0);
        }
    }
};

// BinKeep on bins gathered as the rows are planned (row v needs rows v and v + 1), so that
// slices planned side by side (plan_slices) read the voxels side by side.
template <class T>
struct GatherKeep {
    const Volume& volume;
    const MaterialTable& table;
    const Quantiser<T>& quantiser;
    const SwSample* field;
    const uint16_t* bins;  // SwBins::bins, or null
    const ShearWarpEncoding& e;
    const SwRelevance& relevance;
    bool by_gradient;
    int64_t w;
    Plane* plane;
    void operator()(int v, uint8_t* keep) const {
        gather_rows(volume, table, quantiser, field, bins, e, w, v == 0 ? 0 : v + 1, v + 1, plane);
        BinKeep{e, relevance, by_gradient, *plane}(v, keep);
    }
};

// 8- and 16-bit data under a TF without gradient bins: the kept cells of row v straight from
// the voxels, with no plane of bins. The density bin is non-decreasing in the stored value
// (checked when the tables are made), so a cell's bins span [bin(min), bin(max)] of its
// corners' values, and the cell is kept iff the first relevant bin from bin(min) is at most
// bin(max): two lookups per cell, the same cells as BinKeep.
template <class T>
struct ValueKeep {
    const ShearWarpEncoding& e;
    const T* slice;  // the slice's first voxel
    size_t su, sv;
    const uint16_t* bin;        // per lut_key: density bin
    const uint16_t* first_rel;  // per lut_key: first relevant bin >= bin (bins: none)
    const uint8_t* relevant;    // per lut_key
    const ValueTables* tables;  // t0, lmax, any_kept
    T* col_lo;                  // scratch: nu values each
    T* col_hi;
    void operator()(int v, uint8_t* keep) const { row(v, keep, bin, first_rel, relevant); }
    // The pointers as restrict parameters: keep (uint8_t) could alias the voxels and the
    // tables, and every store would reload them.
    void row(int v, uint8_t* __restrict keep, const uint16_t* __restrict bins,
             const uint16_t* __restrict first, const uint8_t* __restrict rel) const {
        const int cols = e.nu;
        const size_t step = su;
        const T* __restrict r0 = slice + size_t(v) * sv;
        if (!e.linear) {
            for (int u = 0; u < cols; ++u) keep[u] = rel[lut_key(r0[size_t(u) * step])];
            return;
        }
        const T* __restrict r1 = slice + size_t(std::min(v + 1, e.nv - 1)) * sv;
        if (!tables->any_kept) {
            std::memset(keep, 0, size_t(cols));
            return;
        }
        // Two phases. First, without lookups (vectorised for contiguous rows): each
        // column's min and max over the two rows (over the values, not the keys: lut_key
        // wraps signed values), each cell's over its two columns, and the necessary test
        // against t0 and lmax, which drops most cells of a narrow TF at once.
        T* __restrict lo_c = col_lo;
        T* __restrict hi_c = col_hi;
        if (step == 1) {
            for (int c = 0; c < cols; ++c) {
                const T a = r0[c], b = r1[c];
                lo_c[c] = a < b ? a : b, hi_c[c] = a < b ? b : a;
            }
        } else {
            for (int c = 0; c < cols; ++c) {
                const T a = r0[size_t(c) * step], b = r1[size_t(c) * step];
                lo_c[c] = a < b ? a : b, hi_c[c] = a < b ? b : a;
            }
        }
        const auto in_range = [](int64_t x) {  // (only 8- and 16-bit data get here)
            if constexpr (std::is_integral_v<T>)
                return T(std::clamp<int64_t>(x, std::numeric_limits<T>::min(),
                                             std::numeric_limits<T>::max()));
            else
                return T(x);
        };
        const T t0 = in_range(tables->t0), lmax = in_range(tables->lmax);
        const auto candidate = [&](int u, int u1) {
            const T lo = lo_c[u] < lo_c[u1] ? lo_c[u] : lo_c[u1];
            const T hi = hi_c[u] < hi_c[u1] ? hi_c[u1] : hi_c[u];
            return uint8_t((hi >= t0) & (lo <= lmax));
        };
        for (int u = 0; u + 1 < cols; ++u) keep[u] = candidate(u, u + 1);
        keep[cols - 1] = candidate(cols - 1, cols - 1);  // the last cell reaches the padding
        // Then the exact test on the candidates only, found 8 at a time (the bytes past
        // cols are the zero padding of plan_slices).
        for (int u0 = 0; u0 < cols; u0 += 8) {
            uint64_t w;
            std::memcpy(&w, keep + u0, sizeof w);
            for (; w; w &= w - 1) {
                const int u = u0 + __builtin_ctzll(w) / 8, u1 = std::min(u + 1, cols - 1);
                const T lo = lo_c[u] < lo_c[u1] ? lo_c[u] : lo_c[u1];
                const T hi = hi_c[u] < hi_c[u1] ? hi_c[u1] : hi_c[u];
                keep[u] = first[lut_key(lo)] <= bins[lut_key(hi)];
            }
        }
    }
};

// ---- [passes] ----
constexpr int kSideBySide = 16;  // slices of axis 0 planned and filled together

// Pass 1 of `count` slices side by side: for each row v, each slice's kept cells (or
// voxels; keep_rows[g](v, keep)) and from them its runs and row_begin, run.data counting from
// the slice's first sample. Side by side, because along axis 0 slice w + 1's voxels are the
// neighbours of slice w's in memory: planned one after the other, each slice read a cache
// line per voxel (sphere 256^3: 70 ms for axis 0 against 15 for axis 1). Compiled for
// x86-64-v3 and the baseline (core/cpu_dispatch.h), everything inlined.
template <class KeepRow>
VVIS_CPU_CLONES __attribute__((flatten)) void plan_slices(const ShearWarpEncoding& e,
                                                          const KeepRow* keep_rows, Plane* planes,
                                                          SwSlice* slices, int count,
                                                          ChunkArena* arena) {
    // linear: cell rows 0..nv-1 and cells 0..nu-1 (the last ones reach into the padding,
    // used only where the sample sits exactly on the border voxel).
    const int rows = e.nv, cols = e.nu;
    for (int g = 0; g < count; ++g) {
        slices[g].row_begin = ArenaVector<int32_t>(ArenaAllocator<int32_t>(arena));
        slices[g].runs = ArenaVector<SwRun>(ArenaAllocator<SwRun>(arena));
        slices[g].row_begin.assign(size_t(rows) + 1, 0);
        slices[g].sample_count = 0;
        // keep: the kept cells of one row, then 8 zero bytes (the end of every run and word).
        planes[g].keep.assign(size_t(cols + 8), 0);
        planes[g].runs.clear();
    }
    for (int v = 0; v < rows; ++v) {
        for (int g = 0; g < count; ++g) {
            Plane& p = planes[g];
            uint8_t* keep = p.keep.data();
            int64_t samples = slices[g].sample_count;
            keep_rows[g](v, keep);
            // The runs of the row, 8 cells at a time: a run starts at the first kept cell
            // (the lowest set byte of a word, little-endian) and ends at the next one not
            // kept, found with a count of trailing zeros rather than a branch per cell.
            const auto word = [&](int at) {
                uint64_t w;
                std::memcpy(&w, keep + at, sizeof w);
                return w;
            };
            constexpr uint64_t kLow = 0x0101010101010101ull;  // keep bytes are 0 or 1
            static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "cell u is byte u of a word");
            for (int u = 0; u < cols;) {
                const uint64_t w = word(u);
                if (w == 0) {
                    u += 8;
                    continue;
                }
                u += __builtin_ctzll(w) / 8;
                int end = u;
                for (;;) {  // the zero padding ends the row
                    const uint64_t out = ~word(end) & kLow;
                    if (out) {
                        end += __builtin_ctzll(out) / 8;
                        break;
                    }
                    end += 8;
                }
                SwRun run;
                run.start = u;
                run.length = end - u;
                run.data = samples;
                // linear: the columns u..end, two samples each (shearwarp_rle.h).
                samples += e.linear ? 2 * int64_t(end + 1 - u) : int64_t(end - u);
                p.runs.push_back(run);
                u = end;
            }
            slices[g].row_begin[size_t(v) + 1] = int32_t(p.runs.size());
            slices[g].sample_count = samples;
        }
    }
    for (int g = 0; g < count; ++g) {  // at their exact size
        SwSlice& slice = slices[g];
        slice.runs.assign(planes[g].runs.begin(), planes[g].runs.end());
        slice.first_row = 0, slice.last_row = -1;
        int v = 0;
        while (v < rows && slice.row_begin[size_t(v)] == slice.row_begin[size_t(v) + 1]) ++v;
        if (v == rows) continue;
        slice.first_row = v;
        v = rows - 1;
        while (slice.row_begin[size_t(v)] == slice.row_begin[size_t(v) + 1]) --v;
        slice.last_row = v;
    }
}

// Pass 2 of slices [w0, w1), side by side row by row as in plan_slices: their samples into
// the encoding's buffer, each from sample(w, v, u, &s) (copied from the voxel field, or
// quantised from the voxels for the stored samples only); run.data becomes an index into
// that buffer (first[w]: slice w's first sample there).
template <class Sample>
VVIS_CPU_CLONES __attribute__((flatten)) void fill_slices(ShearWarpEncoding& e,
                                                          const Sample& sample,
                                                          const int64_t* first, int w0, int w1) {
    for (int v = 0; v < e.nv; ++v) {
        for (int w = w0; w < w1; ++w) {
            SwSlice& slice = e.slices[size_t(w)];
            SwSample* out = e.samples.data() + first[w];
            for (int k = slice.row_begin[size_t(v)]; k < slice.row_begin[size_t(v) + 1]; ++k) {
                SwRun& run = slice.runs[size_t(k)];
                SwSample* o = out + run.data;
                const int u = run.start, end = run.start + run.length;
                if (e.linear) {
                    // Column by column, rows v and v + 1 side by side (shearwarp_rle.h).
                    for (int c = u; c <= end; ++c) sample(w, v, c, o++), sample(w, v + 1, c, o++);
                } else {
                    for (int c = u; c < end; ++c) sample(w, v, c, o++);
                }
                run.data += first[w];
            }
        }
    }
}

}  // namespace

// ---- [build] ----
ShearWarpEncoding build_shearwarp_encoding(const Scene& scene, int axis, bool linear,
                                           double min_opacity, const SwVoxels* voxel_field,
                                           const SwBins* bin_field) {
    const auto start = std::chrono::steady_clock::now();
    const Volume& volume = *scene.volume;
    const MaterialTable& table = scene.classification->materials();
    ShearWarpEncoding e;
    e.axis = axis;
    shearwarp_slice_axes(axis, &e.axis_u, &e.axis_v);
    const int64_t n[3] = {volume.dims().x, volume.dims().y, volume.dims().z};
    e.nu = int(n[e.axis_u]);
    e.nv = int(n[e.axis_v]);
    e.nw = int(n[axis]);
    e.linear = linear;
    e.gradients = scene.gradients != nullptr && !scene.gradients->empty();
    e.slices.resize(size_t(e.nw));
    const SwRelevance relevance(table, volume.spacing().x, min_opacity);
    const bool by_gradient = table.gradient_bins() > 1;
    const SwSample* field =
        voxel_field && voxel_field->samples.size() == size_t(volume.dims().count())
            ? voxel_field->samples.data()
            : nullptr;
    const uint16_t* bins = field && by_gradient && bin_field &&
                                   bin_field->density_bins == table.density_bins() &&
                                   bin_field->gradient_bins == table.gradient_bins() &&
                                   bin_field->bins.size() == 2 * size_t(volume.dims().count())
                               ? bin_field->bins.data()
                               : nullptr;
    std::atomic<int64_t> encoded{0};
    visit_voxels(volume, [&](const auto* voxels) {
        using T = std::remove_cv_t<std::remove_pointer_t<decltype(voxels)>>;
        const DensityLut lut = density_lut<T>(volume, &table);
        const Quantiser<T> quantiser(volume, scene.gradients.get(), voxels, lut);
        const ValueTables values = value_tables<T>(lut, relevance, table, by_gradient);
        const Dims d = volume.dims();
        const int64_t stride[3] = {1, d.x, d.x * d.y};
        const size_t su = size_t(stride[e.axis_u]), sv = size_t(stride[e.axis_v]);
        // Along axis 0 neighbouring slices are neighbouring voxels: both passes then take
        // kSideBySide slices at a time, row by row (plan_slices); the others one at a time.
        const int group = e.axis == 0 ? kSideBySide : 1;
        const int groups = (e.nw + group - 1) / group;
        // ValueKeep along axis 0 reads the field's x-major copy where there is one.
        const T* x_major =
            e.axis == 0 && voxel_field && field &&
                    voxel_field->x_major.size() == size_t(volume.dims().count()) * sizeof(T)
                ? reinterpret_cast<const T*>(voxel_field->x_major.data())
                : nullptr;
        // Pass 1: runs and sample counts per slice, their arrays in the encoding's arena.
        e.arena = std::make_unique<ChunkArena>();
        ChunkArena* arena = e.arena.get();
        Progress progress(std::string("shear-warp encoding along ") + "xyz"[axis],
                          volume.dims().count());
        tbb::parallel_for(
            tbb::blocked_range<int>(0, groups), [&](const tbb::blocked_range<int>& r) {
                std::vector<Plane> planes(static_cast<size_t>(group));
                std::vector<T> columns(2 *
                                       size_t(e.nu));  // ValueKeep's scratch (one row at a time)
                int64_t count = 0;
                for (int gi = r.begin(); gi != r.end(); ++gi) {
                    const int w0 = gi * group, n = std::min(group, e.nw - w0);
                    SwSlice* slices = e.slices.data() + w0;
                    if (!values.bin.empty()) {
                        std::vector<ValueKeep<T>> keeps;
                        for (int w = w0; w < w0 + n; ++w)
                            keeps.push_back(ValueKeep<T>{
                                e,
                                x_major ? x_major + size_t(w) * size_t(e.nu) * size_t(e.nv)
                                        : voxels + w * stride[e.axis],
                                x_major ? 1 : su, x_major ? size_t(e.nu) : sv, values.bin.data(),
                                values.first_relevant.data(), values.relevant.data(), &values,
                                columns.data(), columns.data() + e.nu});
                        plan_slices(e, keeps.data(), planes.data(), slices, n, arena);
                    } else {
                        std::vector<GatherKeep<T>> keeps;
                        for (int w = w0; w < w0 + n; ++w)
                            keeps.push_back(GatherKeep<T>{volume, table, quantiser, field, bins, e,
                                                          relevance, by_gradient, w,
                                                          &planes[size_t(w - w0)]});
                        plan_slices(e, keeps.data(), planes.data(), slices, n, arena);
                    }
                    for (int g = 0; g < n; ++g)
                        for (const SwRun& run : slices[g].runs) count += run.length;
                    progress.advance(int64_t(n) * e.nu * e.nv);
                }
                encoded += count;
            });
        progress.finish();
        std::vector<int64_t> first(size_t(e.nw) + 1, 0);
        for (int w = 0; w < e.nw; ++w)
            first[size_t(w) + 1] = first[size_t(w)] + e.slices[size_t(w)].sample_count;
        e.samples.resize(size_t(first.back()));  // default-initialised: every sample is written
        // Pass 2: the samples, copied from the voxel field or quantised where runs store them.
        const auto sample = [&](int w, int v, int u, SwSample* s) {
            const size_t idx = size_t(w * stride[e.axis]) + size_t(std::min(v, e.nv - 1)) * sv +
                               size_t(std::min(u, e.nu - 1)) * su;
            *s = field ? field[idx] : quantiser.at(idx);
        };
        tbb::parallel_for(tbb::blocked_range<int>(0, groups),
                          [&](const tbb::blocked_range<int>& r) {
                              for (int gi = r.begin(); gi != r.end(); ++gi)
                                  fill_slices(e, sample, first.data(), gi * group,
                                              std::min(gi * group + group, e.nw));
                          });
    });
    // Nearest: the stored voxels' materials, classified as the composite would.
    if (!linear && size_t(table.density_bins()) * size_t(table.gradient_bins()) <= 65536) {
        e.stored_materials = true;
        tbb::parallel_for(tbb::blocked_range<size_t>(0, e.samples.size(), 4096),
                          [&](const tbb::blocked_range<size_t>& r) {
                              for (size_t i = r.begin(); i != r.end(); ++i) {
                                  SwSample& t = e.samples[i];
                                  const float gx = t.g[0], gy = t.g[1], gz = t.g[2];
                                  t.density = uint16_t(sw_material_index(
                                      table, by_gradient, float(t.density) * (1.0f / 65535.0f),
                                      gx * gx + gy * gy + gz * gz));
                              }
                          });
    }
    e.encoded = encoded;
    e.build_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return e;
}

}  // namespace vvis
