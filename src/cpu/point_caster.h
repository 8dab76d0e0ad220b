// The fast path of raycast-1 (sample, classify, shade, composite) for trilinear
// reconstruction: the same sample positions, optics and skipping rule as raycast.h, with
// the work per sample cut down.
//
//  - Samples come from TrilinearGrid (trilinear_grid.h); nearest and cubic reconstruction
//    keep the general scaffold (raycast.h, Raycast1 in composite_fn.h).
//  - Point sampling needs no front sample: a segment [t_k, t_k+1] takes the material of its
//    front sample, and the last position t1 starts no segment, so it is never fetched. An
//    irrelevant brick's positions are skipped outright (they would all be transparent: the
//    bricks' ranges bound every trilinear sample in them, prepare_scene widens the
//    visibility query by half a material-table bin), and a relevant brick's positions are
//    sampled as one run, without a brick lookup per sample; inside it, a cell whose 8
//    corners are all below the TF's first visible bin (CellMask, cached per scene by the
//    renderer) is not interpolated. From an irrelevant brick the ray leaps as far as the
//    scene's chessboard distance to the nearest relevant brick allows (Scene::brick_leap),
//    landing on a position the brick walk would also have skipped to or past. The image is
//    the same with skipping on or off, bit for bit.
//  - A TF without gradient dependence is looked up per density bin; opacity and emission
//    weight of a full step are tabulated per bin once per frame (the last, shorter segment
//    of a ray computes its own).
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

#include "classify/optics.h"
#include "cpu/composite_fn.h"
#include "cpu/trilinear_grid.h"

namespace vvis {

// Per density bin of a TF without gradient dependence: the material and a full step's
// opacity and emission weight.
struct BinOptics {
    const Material* material = nullptr;
    double alpha = 0, weight = 0;
    bool transparent = true, lit = false, specular = false;
    int exponent = -1;  // the glossiness when it is an integer specular_power squares
};

inline std::vector<BinOptics> bin_optics(const MaterialTable& table, double step) {
    std::vector<BinOptics> bins(size_t(table.density_bins()));
    for (int b = 0; b < table.density_bins(); ++b) {
        const Material& m = table.at_bins(b, 0);
        BinOptics& o = bins[size_t(b)];
        o.material = &m;
        o.transparent = m.transparent();
        o.lit = m.needs_lighting();
        o.specular = !(m.specular == Rgb{});
        const int e = int(m.glossiness);
        if (float(e) == m.glossiness && e >= 0 && e <= 1024) o.exponent = e;
        if (o.transparent) continue;
        o.alpha = segment_alpha(m.tau, step);
        o.weight = segment_emission_weight(m.tau, step);
    }
    return bins;
}

// The density below which every bin is transparent (0 when bin 0 is not).
inline double transparent_below(const MaterialTable& table, const std::vector<BinOptics>& bins) {
    int b = 0;
    while (b < table.density_bins() && bins[size_t(b)].transparent) ++b;
    if (b == 0) return 0;
    if (b == table.density_bins()) return 2;  // nothing visible at all
    // density_bin(d) >= b when d >= the density half a bin below bin b; a millionth of a
    // bin lower, so that density_bin's float rounding cannot make a sample just above it
    // fall into a visible bin and be rejected.
    return table.bin_density(b) - (0.5 + 1e-6) * table.density_bin_width();
}

// specular_power (classify) for an integer exponent, inline: the same squarings in the
// same order, so the same result.
VVIS_HOT float power_int(float x, int e) {
    float result = 1, base = x;
    for (int k = e; k > 0; k >>= 1) {
        if (k & 1) result *= base;
        base *= base;
    }
    return result;
}

// classify's shade() (q = emission + diffuse |n.l| + specular |n.h|^glossiness), inline and
// without the power where the material has no specular term.
VVIS_HOT Rgb shade_inline(const BinOptics& o, const LightTerms& lt) {
    const Material& m = *o.material;
    const float d = lt.n_dot_l;
    const float s = !o.specular       ? 0.0f
                    : o.exponent >= 0 ? power_int(lt.n_dot_h, o.exponent)
                                      : specular_power(lt.n_dot_h, m.glossiness);
    return {m.emission.r + m.diffuse.r * d + m.specular.r * s,
            m.emission.g + m.diffuse.g * d + m.specular.g * s,
            m.emission.b + m.diffuse.b * d + m.specular.b * s};
}

// The value below which raycast-1's samples are all transparent (-infinity when there is
// no such value): from the transparent bins at the bottom of a TF without gradient
// dependence.
template <class T>
float raycast1_reject(const MaterialTable& table, const std::vector<BinOptics>& bins,
                      const TrilinearGrid<T>& grid) {
    const double below = transparent_below(table, bins);
    if (table.gradient_bins() > 1 || !(below > 0)) return -std::numeric_limits<float>::infinity();
    return grid.value_below(below);
}

// raycast-1's ray function on TrilinearGrid samples.
template <class T>
class Raycast1Point {
  public:
    // reject_below: a value below which every sample is transparent (raycast1_reject).
    Raycast1Point(const Common& c, const TrilinearGrid<T>& grid, const BinOptics* bins,
                  float reject_below)
        : c_(c),
          grid_(&grid),
          table_(&c.classification->materials()),
          bins_(bins),
          by_gradient_(table_->gradient_bins() > 1),
          reject_below_(reject_below),
          headlight_(c.light.x == c.half.x && c.light.y == c.half.y && c.light.z == c.half.z) {}
    void begin() { acc_.reset(); }
    bool relevant(int64_t brick) const { return c_.visible[brick] != 0; }
    const uint8_t* visible() const { return c_.visible; }
    bool terminated() const { return acc_.stopped; }
    void finish(float* p) const { acc_.finish(p); }

    // The segment of `length` (a full step when `full`) behind a sample of this value
    // (TrilinearGrid::value).
    VVIS_HOT bool visit(float value, const typename TrilinearGrid<T>::Cell& cell, double length,
                        bool full) {
        if (value < reject_below_) return true;  // in the transparent bins at the bottom
        const float density = grid_->density(value);
        if (!by_gradient_) {
            const BinOptics& o = bins_[table_->density_bin(density)];
            if (o.transparent) return true;
            const LightTerms lt = o.lit ? lighting(cell) : LightTerms{};
            const Rgb q = shade_inline(o, lt);
            if (full) return add(q, o.alpha, o.weight);
            const float tau = o.material->tau;
            return add(q, segment_alpha(tau, length), segment_emission_weight(tau, length));
        }
        float3 g;
        float len = 0;
        if (grid_->has_gradients()) {
            g = grid_->gradient(cell);
            len = std::sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
        }
        const Material& m = table_->lookup(density, float(len * c_.inv_gradient_max));
        if (m.transparent()) return true;
        const LightTerms lt =
            m.needs_lighting() ? light_terms(g, len, c_.light, c_.half) : LightTerms{};
        return add(shade(m, lt.n_dot_l, lt.n_dot_h), segment_alpha(m.tau, length),
                   segment_emission_weight(m.tau, length));
    }

  private:
    // light_terms (lighting.h) as |g.l| / |g|: the same terms, one division, and one dot
    // product for a headlight (half vector = light).
    VVIS_HOT LightTerms lighting(const typename TrilinearGrid<T>::Cell& cell) const {
        if (!grid_->has_gradients()) return {};
        const float3 g = grid_->gradient(cell);
        const float length = std::sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
        if (!(length > 1e-12f)) return {};
        const float inv = 1.0f / length;
        const Vec3f &l = c_.light, &h = c_.half;
        const float n_dot_l = std::fabs(g.x * l.x + g.y * l.y + g.z * l.z) * inv;
        return {n_dot_l, headlight_ ? n_dot_l : std::fabs(g.x * h.x + g.y * h.y + g.z * h.z) * inv};
    }
    VVIS_HOT bool add(const Rgb& q, double alpha, double w) {
        return acc_.add(q.r * w, q.g * w, q.b * w, alpha, c_.threshold);
    }

    Common c_;
    const TrilinearGrid<T>* grid_;
    const MaterialTable* table_;
    const BinOptics* bins_;
    bool by_gradient_;
    float reject_below_;
    bool headlight_;
    Accumulator acc_;
};

// clip_to_box (camera.h) with the ray's inverse direction: no divisions.
inline bool clip(const double o[3], const double d[3], const double inv_d[3],
                 const double box_max[3], double* t0, double* t1) {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) {
            if (o[a] < 0 || o[a] > box_max[a]) return false;
            continue;
        }
        double ta = -o[a] * inv_d[a], tb = (box_max[a] - o[a]) * inv_d[a];
        if (ta > tb) std::swap(ta, tb);
        lo = std::max(lo, ta);
        hi = std::min(hi, tb);
    }
    *t0 = lo;
    *t1 = hi;
    return lo <= hi;
}

// cast_rays (raycast.h) for point-sampling ray functions: fn.visit(value, cell, length,
// full) per segment front, skipping as described at the top of this file.
// With skipping, a cell the mask clears is not interpolated (the ray function would find
// the sample transparent: the mask is built for its reject threshold).
template <class T, class Fn, class MakeFn>
Image cast_point_rays(const RayFrame& frame, const View& view, bool skipping,
                      const TrilinearGrid<T>& shared_grid, const CellMask* mask, MakeFn make,
                      RenderStats* stats) {
    const Scene& scene = *frame.scene;
    Image image(view.width, view.height);
    const BrickGrid* bricks = scene.bricks.get();
    skipping = skipping && bricks;
    // The leap distances belong to the scene's brick visibility: used only when the ray
    // function skips by that.
    const uint8_t* leap = !scene.brick_leap.empty() &&
                                  scene.brick_leap.size() == scene.brick_visible.size() &&
                                  make().visible() == scene.brick_visible.data()
                              ? scene.brick_leap.data()
                              : nullptr;
    if (!skipping) mask = nullptr;
    const int tile = std::max(1, frame.settings->tile_size);
    const int tiles_x = (view.width + tile - 1) / tile, tiles_y = (view.height + tile - 1) / tile;
    RayCounters counters;
    const double inv_sp[3] = {1 / frame.spacing[0], 1 / frame.spacing[1], 1 / frame.spacing[2]};
    const int64_t bsize = bricks ? bricks->brick_size() : 1;
    int bshift = -1;  // log2 of a power-of-two brick size
    for (int b = 0; b < 31; ++b)
        if (int64_t(1) << b == bsize) bshift = b;
    const double step = frame.step, inv_step = 1 / frame.step;

    tbb::parallel_for(
        tbb::blocked_range<int>(0, tiles_x * tiles_y), [&](const tbb::blocked_range<int>& r) {
            int64_t n_samples = 0, n_skipped = 0, n_terminated = 0, n_rays = 0;
            Fn fn = make();
            // 1 / direction, 0 along an axis the ray does not move on: one for every ray of
            // an orthographic camera.
            double inv_d[3] = {0, 0, 0};
            const auto inverse = [](const double dd[3], double inv[3]) {
                for (int a = 0; a < 3; ++a) inv[a] = dd[a] != 0 ? 1 / dd[a] : 0;
            };
            if (!frame.camera.perspective) {
                const double forward[3] = {frame.camera.forward.x, frame.camera.forward.y,
                                           frame.camera.forward.z};
                inverse(forward, inv_d);
            }
            // Copies the compiler may keep in registers.
            const TrilinearGrid<T> grid = shared_grid;
            typename TrilinearGrid<T>::Cell cell;
            for (int t = r.begin(); t != r.end(); ++t) {
                if (frame.settings->cancelled()) break;
                const int x0 = (t % tiles_x) * tile, y0 = (t / tiles_x) * tile;
                for (int py = y0; py < std::min(y0 + tile, view.height); ++py) {
                    for (int px = x0; px < std::min(x0 + tile, view.width); ++px) {
                        Vec3 o, d;
                        frame.camera.ray(px, py, &o, &d);
                        const double dd[3] = {d.x, d.y, d.z}, oo[3] = {o.x, o.y, o.z};
                        if (frame.camera.perspective) inverse(dd, inv_d);
                        double t0, t1;
                        if (!clip(oo, dd, inv_d, scene.box_max, &t0, &t1)) continue;
                        if (frame.camera.perspective) t0 = std::max(t0, 0.0);
                        if (t1 < t0) continue;
                        ++n_rays;
                        fn.begin();
                        // Positions t0 + k*step, k = 0..last_k, then t1 when short of it; a
                        // segment starts at each but the last: fronts k = 0..fronts-1.
                        const int64_t last_k = int64_t(std::floor((t1 - t0) * inv_step + 1e-9));
                        const bool extra = t1 - (t0 + double(last_k) * step) > 1e-9 * step;
                        const int64_t fronts = last_k + (extra ? 1 : 0);
                        const double last_length = t1 - (t0 + double(last_k) * step);
                        if (fronts == 0) {
                            fn.finish(image.pixel(px, py));
                            continue;
                        }
                        // The fronts' positions in fixed point (first and last in voxels).
                        const double tl = t0 + double(fronts - 1) * step;
                        const double first[3] = {(o.x + d.x * t0) * inv_sp[0],
                                                 (o.y + d.y * t0) * inv_sp[1],
                                                 (o.z + d.z * t0) * inv_sp[2]};
                        const double last[3] = {(o.x + d.x * tl) * inv_sp[0],
                                                (o.y + d.y * tl) * inv_sp[1],
                                                (o.z + d.z * tl) * inv_sp[2]};
                        FixedPoint start, delta, q;
                        grid.fixed_ray(first, last, fronts, &start, &delta);
                        const auto at = [&](int64_t k) {
                            FixedPoint p;
                            for (int a = 0; a < 3; ++a) p.v[a] = start.v[a] + k * delta.v[a];
                            return p;
                        };
                        // One front: interpolate (unless the mask rules the cell out), visit,
                        // step q on; false when the ray is done.
                        const auto sample = [&](int64_t k) __attribute__((always_inline)) {
                            const int64_t i = grid.voxel(q, 0), j = grid.voxel(q, 1),
                                          k3 = grid.voxel(q, 2);
                            bool more = true;
                            if (!mask || mask->may_reach(i, j, k3)) {
                                grid.locate(q, grid.base(i, j, k3), &cell);
                                const float value = grid.value(cell);
                                const bool full = k < last_k;
                                more = fn.visit(value, cell, full ? step : last_length, full);
                            }
                            for (int a = 0; a < 3; ++a) q.v[a] += delta.v[a];
                            return more;
                        };
                        bool go = true;
                        q = start;
                        if (!skipping) {
                            int64_t k = 0;
                            for (; go && k < fronts; ++k) go = sample(k);
                            n_samples += k;
                        } else {
                            // A brick's exit distance on axis a: its far face (side 1 ahead,
                            // 0 behind) times exit_scale plus exit_base (+inf along a zero axis).
                            double exit_scale[3], exit_base[3];
                            int64_t exit_side[3];
                            for (int a = 0; a < 3; ++a) {
                                exit_side[a] = dd[a] > 0 ? 1 : 0;
                                exit_scale[a] = double(bsize) * frame.spacing[a] * inv_d[a];
                                exit_base[a] = dd[a] != 0 ? -oo[a] * inv_d[a] : 1e300;
                            }
                            // Positions per voxel of movement along the fastest axis,
                            // from the fixed-point step itself.
                            int64_t fastest = 1;
                            for (int a = 0; a < 3; ++a)
                                fastest =
                                    std::max(fastest, delta.v[a] < 0 ? -delta.v[a] : delta.v[a]);
                            const double positions_per_voxel = kFixedOne / double(fastest);
                            bool placed = true;  // q is position k
                            for (int64_t k = 0; go && k < fronts;) {
                                if (!placed) q = at(k);
                                placed = true;
                                const int64_t k_start = k;
                                // The brick of the voxel (cell corner) that holds position k,
                                // where the ray leaves it, and the first position beyond (the
                                // brick holds position k, so truncation is floor here).
                                int64_t b[3];
                                for (int a = 0; a < 3; ++a)
                                    b[a] = bshift >= 0 ? grid.voxel(q, a) >> bshift
                                                       : grid.voxel(q, a) / bsize;
                                double t_exit = 1e300;
                                for (int a = 0; a < 3; ++a)
                                    t_exit = std::min(
                                        t_exit,
                                        exit_scale[a] * double(b[a] + exit_side[a]) + exit_base[a]);
                                const double f = (t_exit - t0) * inv_step;
                                const int64_t next =
                                    f < double(fronts) ? std::max(k + 1, int64_t(f) + 1) : fronts;
                                const int64_t bi = bricks->brick_index(b[0], b[1], b[2]);
                                if (!fn.relevant(bi)) {
                                    ++n_skipped;
                                    k = next;
                                    // Leap: (D - 1) bricks less half a voxel of slack for
                                    // the fixed-point positions, as whole steps.
                                    if (leap && leap[bi] > 1) {
                                        const double room =
                                            double(leap[bi] - 1) * double(bsize) - 0.5;
                                        const int64_t far =
                                            k_start + int64_t(room * positions_per_voxel);
                                        if (far > k) k = std::min(far, fronts);
                                    }
                                    placed = false;
                                    continue;
                                }
                                const int64_t first = k;
                                for (; go && k < next; ++k) go = sample(k);
                                n_samples += k - first;
                            }
                        }
                        if (fn.terminated()) ++n_terminated;
                        fn.finish(image.pixel(px, py));
                    }
                }
            }
            counters.add(n_samples, n_skipped, n_terminated, n_rays);
        });
    counters.report(stats, frame.settings->cancelled());
    return image;
}

}  // namespace vvis
