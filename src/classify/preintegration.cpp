#include "classify/preintegration.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "classify/optics.h"
#include "classify/quadrature.h"
#include "core/error.h"

namespace vvis {

DensityProfile density_profile(const TransferFunction& tf, double sx, int bins, double lo,
                               double hi) {
    VVIS_CHECK(bins >= 2 && sx > 0 && lo >= 0 && hi <= 1 && hi > lo);
    DensityProfile p;
    p.lo = lo, p.hi = hi;
    p.tau.resize(size_t(bins));
    p.emission.resize(size_t(bins));
    p.diffuse.resize(size_t(bins));
    p.specular.resize(size_t(bins));
    p.glossiness.assign(size_t(bins), 1.0f);
    for (int k = 0; k < bins; ++k) {
        const double d = lo + (hi - lo) * double(k) / double(bins - 1);
        for (const TfItem& item : tf.items) {
            if (!item.enabled) continue;
            double g = 0.5;
            bool contains = false;
            if (const auto* b = std::get_if<BoxItem>(&item.shape)) {
                contains = b->density.contains(d);
                g = std::clamp(0.5, b->gradient.min, b->gradient.max);
            } else if (const auto* c = std::get_if<CurveItem>(&item.shape)) {
                contains = d >= c->points.front().density && d <= c->points.back().density;
            } else {
                const auto& t = std::get<TriangleItem>(item.shape);
                contains = std::fabs(d - t.density) <= t.half_width;
                g = t.gradient_max;
            }
            if (!contains) continue;
            const Material m = item_material(item, d, g, sx);
            p.tau[size_t(k)] = m.tau;
            p.emission[size_t(k)] = m.emission;
            p.diffuse[size_t(k)] = m.diffuse;
            p.specular[size_t(k)] = m.specular;
            p.glossiness[size_t(k)] = m.glossiness;
            break;
        }
    }
    return p;
}

namespace {

struct Accum {
    double c[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};  // emission, diffuse, specular RGB
};

inline void add_components(double* out, double w, const Rgb& e0, const Rgb& e1, double f,
                           int offset) {
    out[offset + 0] += w * (e0.r + f * (e1.r - e0.r));
    out[offset + 1] += w * (e0.g + f * (e1.g - e0.g));
    out[offset + 2] += w * (e0.b + f * (e1.b - e0.b));
}

}  // namespace

PreIntegrated integrate_segment_profile(const DensityProfile& p, double front, double back,
                                        double delta) {
    const int bins = int(p.tau.size());
    const double scale = double(bins - 1);
    const auto at = [&](double d) { return std::clamp((d - p.lo) / (p.hi - p.lo), 0.0, 1.0); };
    const double xf = at(front) * scale;
    const double xb = at(back) * scale;
    const auto value_at = [&](double x, int k0) {  // tau at bin coordinate x in [k0, k0+1]
        const int k1 = std::min(k0 + 1, bins - 1);
        return p.tau[size_t(k0)] + (x - k0) * (p.tau[size_t(k1)] - p.tau[size_t(k0)]);
    };
    if (std::fabs(xb - xf) < 1e-9) {  // the diagonal: constant density along the segment
        const int k0 = std::clamp(int(std::floor(xf)), 0, bins - 2);
        const double f = xf - k0, tau = value_at(xf, k0);
        const double w = segment_emission_weight(tau, delta);
        const auto mix = [&](const std::vector<Rgb>& v) {
            const Rgb& a = v[size_t(k0)];
            const Rgb& b = v[size_t(k0 + 1)];
            return Rgb{float(w * (a.r + f * (b.r - a.r))), float(w * (a.g + f * (b.g - a.g))),
                       float(w * (a.b + f * (b.b - a.b)))};
        };
        PreIntegrated r;
        r.alpha = float(segment_alpha(tau, delta));
        r.emission = mix(p.emission);
        r.diffuse = mix(p.diffuse);
        r.specular = mix(p.specular);
        return r;
    }
    Accum acc;
    double depth = 0;  // optical depth accumulated so far
    // Walk the segment through the bin intervals it crosses; u in [0,1] along the segment.
    const double dir = xb >= xf ? 1.0 : -1.0;
    double x = xf;
    while (true) {
        const double remaining = (xb - x) * dir;
        if (remaining <= 1e-12) break;
        int k0 = int(std::floor(x));
        if (dir < 0 && double(k0) == x) k0 -= 1;
        k0 = std::clamp(k0, 0, bins - 2);
        const double edge = dir > 0 ? double(k0 + 1) : double(k0);
        const double x_end = dir > 0 ? std::min(edge, xb) : std::max(edge, xb);
        const double span_u = std::fabs(x_end - x) / std::fabs(xb - xf);
        const double length = span_u * delta;
        const double tau_a = value_at(x, k0), tau_b = value_at(x_end, k0);
        // Subdivide so no panel has optical depth above 1.
        const double od = 0.5 * (tau_a + tau_b) * length;
        const int panels = std::max(1, int(std::ceil(od)));
        for (int q = 0; q < panels; ++q) {
            const double xa = x + (x_end - x) * q / panels;
            const double xz = x + (x_end - x) * (q + 1) / panels;
            const double len = length / panels;
            const double ta = value_at(xa, k0), tz = value_at(xz, k0);
            for (int g = 0; g < 8; ++g) {
                const GaussNode gn = gauss8(g);
                const double w = gn.w * len;
                const double s = gn.s;  // fraction along the panel
                // Exact optical depth inside the panel: tau linear from ta to tz.
                const double od_in = len * (ta * s + 0.5 * (tz - ta) * s * s);
                const double atten = std::exp(-(depth + od_in));
                const double xs = xa + (xz - xa) * s;
                const int kk = std::clamp(int(std::floor(xs)), 0, bins - 2);
                const double f = xs - kk;
                add_components(acc.c, w * atten, p.emission[size_t(kk)], p.emission[size_t(kk + 1)],
                               f, 0);
                add_components(acc.c, w * atten, p.diffuse[size_t(kk)], p.diffuse[size_t(kk + 1)],
                               f, 3);
                add_components(acc.c, w * atten, p.specular[size_t(kk)], p.specular[size_t(kk + 1)],
                               f, 6);
            }
            depth += 0.5 * (ta + tz) * len;
            if (depth > 40) break;  // transmittance below 4e-18
        }
        x = x_end;
        if (depth > 40) break;  // transmittance below 4e-18
    }
    PreIntegrated r;
    r.alpha = float(-std::expm1(-depth));
    r.emission = {float(acc.c[0]), float(acc.c[1]), float(acc.c[2])};
    r.diffuse = {float(acc.c[3]), float(acc.c[4]), float(acc.c[5])};
    r.specular = {float(acc.c[6]), float(acc.c[7]), float(acc.c[8])};
    return r;
}

namespace {

PreIntegrated constant_segment(const DensityProfile& p, int k, double delta) {
    const double tau = p.tau[size_t(k)];
    const double w = segment_emission_weight(tau, delta);
    PreIntegrated r;
    r.alpha = float(segment_alpha(tau, delta));
    const auto sc = [w](const Rgb& c) {
        return Rgb{float(c.r * w), float(c.g * w), float(c.b * w)};
    };
    r.emission = sc(p.emission[size_t(k)]);
    r.diffuse = sc(p.diffuse[size_t(k)]);
    r.specular = sc(p.specular[size_t(k)]);
    return r;
}

template <class Real>
void build_alpha(const DensityProfile& p, double delta, std::vector<float>& alpha) {
    const int n = int(p.tau.size());
    const Real h = Real(1) / Real(n - 1);
    std::vector<Real> integral(size_t(n), Real(0));  // T(d_k) by the trapezoid rule
    for (int k = 1; k < n; ++k)
        integral[size_t(k)] = integral[size_t(k - 1)] +
                              h * (Real(p.tau[size_t(k - 1)]) + Real(p.tau[size_t(k)])) / Real(2);
    tbb::parallel_for(0, n, [&](int i) {
        for (int j = 0; j < n; ++j) {
            Real mean_tau;
            if (i == j) {
                mean_tau = Real(p.tau[size_t(i)]);
            } else {
                mean_tau = (integral[size_t(j)] - integral[size_t(i)]) / (Real(j - i) * h);
            }
            alpha[size_t(i) * size_t(n) + size_t(j)] = float(-std::expm1(-Real(delta) * mean_tau));
        }
    });
}

}  // namespace

// The colour of one bin interval [a, a+1] crossed in `length` world units, forward
// (density rising) or backward, with attenuation inside it: 9 components (emission,
// diffuse, specular RGB) and the interval's optical depth. Tau and the components are
// linear in t; the optical depth is exact at the Gauss-Legendre nodes; panels of optical
// depth <= 1.
static void interval_integral(const DensityProfile& p, int a, bool forward, double length,
                              double* c, double* depth_out) {
    const int k0 = forward ? a : a + 1, k1 = forward ? a + 1 : a;
    const double t0 = p.tau[size_t(k0)], t1 = p.tau[size_t(k1)];
    const Rgb* comps[3][2] = {{&p.emission[size_t(k0)], &p.emission[size_t(k1)]},
                              {&p.diffuse[size_t(k0)], &p.diffuse[size_t(k1)]},
                              {&p.specular[size_t(k0)], &p.specular[size_t(k1)]}};
    for (int i = 0; i < 9; ++i) c[i] = 0;
    const double od = 0.5 * (t0 + t1) * length;
    const int panels = std::max(1, int(std::ceil(od)));
    double depth = 0;
    for (int q = 0; q < panels; ++q) {
        const double fa = double(q) / panels, fz = double(q + 1) / panels;
        const double len = length / panels;
        const double ta = t0 + fa * (t1 - t0), tz = t0 + fz * (t1 - t0);
        for (int g = 0; g < 8; ++g) {
            const GaussNode gn = gauss8(g);
            const double w = gn.w * len;
            const double s = gn.s;
            const double atten = std::exp(-(depth + len * (ta * s + 0.5 * (tz - ta) * s * s)));
            const double f = fa + (fz - fa) * s;
            for (int k = 0; k < 3; ++k)
                add_components(c, w * atten, *comps[k][0], *comps[k][1], f, 3 * k);
        }
        depth += 0.5 * (ta + tz) * len;
        if (depth > 40 && q + 1 < panels) {  // transmittance below 4e-18: the rest is dark
            depth = od;                      // the interval's own optical depth is exact
            break;
        }
    }
    *depth_out = depth;
}

// Attenuated colour for every (front i, back j), O(bins^2): along one diagonal j - i = m
// every entry crosses |m| bin intervals of the same length delta/|m|, so the intervals'
// own integrals are computed once per diagonal and the entries follow by sliding the
// window: C(i) = c(i) + exp(-od(i)) * (C(i+1) - exp(-(depth of i+1 .. i+m-1)) c(i+m)).
// Each step multiplies earlier rounding by exp(-od) <= 1, so the sweep is stable in
// double (absolute error <= bins * 1e-16 * max colour).
static void build_attenuated_colors(const DensityProfile& p, double delta,
                                    std::vector<std::array<Rgb, 3>>& colors) {
    const int n = int(p.tau.size());
    // The sweep's subtractions can leave -1e-18 where the colour is 0: clamp at 0.
    const auto store = [&](int i, int j, const double* c) {
        const auto f = [c](int k) { return float(std::max(0.0, c[k])); };
        colors[size_t(i) * size_t(n) + size_t(j)] = {Rgb{f(0), f(1), f(2)}, Rgb{f(3), f(4), f(5)},
                                                     Rgb{f(6), f(7), f(8)}};
    };
    for (int i = 0; i < n; ++i) {
        const PreIntegrated e = constant_segment(p, i, delta);
        colors[size_t(i) * size_t(n) + size_t(i)] = {e.emission, e.diffuse, e.specular};
    }
    tbb::parallel_for(1, n, [&](int m) {
        const double length = delta / m;
        for (const bool forward : {true, false}) {
            // Interval a lies between bins a and a+1; a window of m intervals starting at
            // bin i covers intervals i .. i+m-1 (forward: i -> i+m; backward: i+m -> i).
            std::vector<double> c(size_t(n - 1) * 9), od(size_t(n - 1));
            for (int a = 0; a < n - 1; ++a)
                interval_integral(p, a, forward, length, &c[size_t(a) * 9], &od[size_t(a)]);
            // Forward rays sweep the window start down from the last one, backward rays up
            // from 0: either way the interval that enters is the new front and the one that
            // leaves was the back, so no step divides by a transmittance.
            const int last = n - 1 - m;
            int i = forward ? last : 0;
            double acc[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
            double depth = 0;              // optical depth of the window's intervals
            for (int r = 0; r < m; ++r) {  // the first window, composited in ray order
                const int a = forward ? i + r : i + m - 1 - r;
                const double t = std::exp(-depth);
                for (int k = 0; k < 9; ++k) acc[k] += t * c[size_t(a) * 9 + k];
                depth += od[size_t(a)];
            }
            while (true) {
                if (forward)
                    store(i, i + m, acc);
                else
                    store(i + m, i, acc);
                if (forward ? i == 0 : i == last) break;
                const int enter = forward ? i - 1 : i + m;  // new front interval
                const int leave = forward ? i + m - 1 : i;  // old back interval
                const double kept = depth - od[size_t(leave)];
                const double tail = std::exp(-kept), front = std::exp(-od[size_t(enter)]);
                for (int k = 0; k < 9; ++k)
                    acc[k] = c[size_t(enter) * 9 + k] +
                             front * (acc[k] - tail * c[size_t(leave) * 9 + k]);
                depth = kept + od[size_t(enter)];
                i += forward ? -1 : 1;
            }
        }
    });
}

PreIntegrationTable::PreIntegrationTable(const TransferFunction& tf, double sx,
                                         const PreIntegrationOptions& o)
    : PreIntegrationTable(density_profile(tf, sx, o.bins, o.density_lo, o.density_hi), o) {}

PreIntegrationTable::PreIntegrationTable(DensityProfile profile, const PreIntegrationOptions& o)
    : bins_(int(profile.tau.size())), options_(o), profile_(std::move(profile)) {
    options_.bins = bins_;
    options_.density_lo = profile_.lo, options_.density_hi = profile_.hi;
    VVIS_CHECK(bins_ >= 2 && o.delta > 0 && profile_.hi > profile_.lo);
    const double scale = double(bins_ - 1) / (profile_.hi - profile_.lo);
    scale_ = float(scale);
    offset_ = float(0.5 - profile_.lo * scale);
    VVIS_CHECK(profile_.emission.size() == profile_.tau.size() &&
               profile_.diffuse.size() == profile_.tau.size() &&
               profile_.specular.size() == profile_.tau.size() &&
               profile_.glossiness.size() == profile_.tau.size());
    const int n = bins_;
    alpha_.assign(size_t(n) * size_t(n), 0.0f);
    if (o.double_precision)
        build_alpha<double>(profile_, o.delta, alpha_);
    else
        build_alpha<float>(profile_, o.delta, alpha_);
    if (o.color == PreIntegrationColor::None) return;
    colors_.assign(size_t(n) * size_t(n), std::array<Rgb, 3>{});
    if (o.color == PreIntegrationColor::MeanValue) {
        // vvis manual eq. 6.6: the plain mean of each component over the segment, times delta.
        std::vector<double> prefix(size_t(n) * 9, 0.0);
        const auto comp = [&](int k, int c) -> double {
            const Rgb& v = c < 3   ? profile_.emission[size_t(k)]
                           : c < 6 ? profile_.diffuse[size_t(k)]
                                   : profile_.specular[size_t(k)];
            return c % 3 == 0 ? v.r : c % 3 == 1 ? v.g : v.b;
        };
        for (int k = 1; k < n; ++k)
            for (int c = 0; c < 9; ++c)
                prefix[size_t(k) * 9 + c] =
                    prefix[size_t(k - 1) * 9 + c] + 0.5 * (comp(k - 1, c) + comp(k, c));
        tbb::parallel_for(0, n, [&](int i) {
            for (int j = 0; j < n; ++j) {
                double m[9];
                for (int c = 0; c < 9; ++c)
                    m[c] = (i == j ? comp(i, c)
                                   : (prefix[size_t(j) * 9 + c] - prefix[size_t(i) * 9 + c]) /
                                         double(j - i)) *
                           o.delta;
                colors_[size_t(i) * size_t(n) + size_t(j)] = {
                    Rgb{float(m[0]), float(m[1]), float(m[2])},
                    Rgb{float(m[3]), float(m[4]), float(m[5])},
                    Rgb{float(m[6]), float(m[7]), float(m[8])}};
            }
        });
        return;
    }
    build_attenuated_colors(profile_, o.delta, colors_);
}

}  // namespace vvis
