#include "classify/segment.h"

#include <algorithm>
#include <cmath>

#include "classify/optics.h"
#include "classify/quadrature.h"

namespace vvis {

namespace {

struct Interval {
    double lo = 0, hi = 1;
    bool empty() const { return !(lo <= hi); }
};

// {u in [0,1] : a + b u >= 0}
Interval half_line(double a, double b) {
    if (b == 0) return a >= 0 ? Interval{0, 1} : Interval{1, 0};
    const double root = -a / b;
    return b > 0 ? Interval{std::max(0.0, root), 1} : Interval{0, std::min(1.0, root)};
}
Interval intersect(Interval x, Interval y) {
    return {std::max(x.lo, y.lo), std::min(x.hi, y.hi)};
}

// u-interval where v0 + (v1 - v0) u lies in [lo, hi].
Interval within(double v0, double v1, double lo, double hi) {
    return intersect(half_line(v0 - lo, v1 - v0), half_line(hi - v0, -(v1 - v0)));
}

Interval item_interval(const TfItem& item, const SegmentSample& f, const SegmentSample& b) {
    if (const auto* box = std::get_if<BoxItem>(&item.shape))
        return intersect(within(f.density, b.density, box->density.min, box->density.max),
                         within(f.gradient, b.gradient, box->gradient.min, box->gradient.max));
    if (const auto* c = std::get_if<CurveItem>(&item.shape))
        return within(f.density, b.density, c->points.front().density, c->points.back().density);
    const auto& t = std::get<TriangleItem>(item.shape);
    const double k = t.half_width / t.gradient_max;
    // d - d0 <= k g  and  d0 - d <= k g, with d, g linear in u.
    Interval r = within(f.gradient, b.gradient, t.gradient_min, t.gradient_max);
    r = intersect(r, half_line(k * f.gradient - (f.density - t.density),
                               k * (b.gradient - f.gradient) - (b.density - f.density)));
    r = intersect(r, half_line(k * f.gradient + (f.density - t.density),
                               k * (b.gradient - f.gradient) + (b.density - f.density)));
    return r;
}

double dot(const Vec3f& a, const Vec3f& b) {
    return double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z;
}

struct Lit {
    double nl = 0, nh = 0;  // |n.l|, |n.h| of the unit interpolated normal (0 if none)
};

Lit lighting_at(const SegmentSample& f, const SegmentSample& b, double u,
                const LightDirections& L) {
    const Vec3f n{float(f.normal.x + u * (b.normal.x - f.normal.x)),
                  float(f.normal.y + u * (b.normal.y - f.normal.y)),
                  float(f.normal.z + u * (b.normal.z - f.normal.z))};
    const double len = std::sqrt(dot(n, n));
    if (len < 1e-12) return {};
    return {std::fabs(dot(n, L.light)) / len, std::fabs(dot(n, L.half)) / len};
}

void add_source(const Material& m, const Lit& lit, double w, double* c) {
    const double s = m.specular == Rgb{} ? 0.0 : std::pow(lit.nh, double(m.glossiness));
    c[0] += w * (m.emission.r + m.diffuse.r * lit.nl + m.specular.r * s);
    c[1] += w * (m.emission.g + m.diffuse.g * lit.nl + m.specular.g * s);
    c[2] += w * (m.emission.b + m.diffuse.b * lit.nl + m.specular.b * s);
}

}  // namespace

SegmentIntegrator::SegmentIntegrator(const TransferFunction& tf, double sx) : tf_(tf), sx_(sx) {
    for (const TfItem& item : tf_.items)
        if (item.enabled) enabled_.push_back(&item);
}

RgbaD SegmentIntegrator::integrate(const SegmentSample& f, const SegmentSample& b, double length,
                                   const LightDirections& L) const {
    // Per-thread scratch: no allocation per call once warm, and no cap on items or cuts.
    thread_local std::vector<double> cuts;
    thread_local std::vector<Interval> ranges;
    cuts.clear();
    ranges.resize(enabled_.size());
    const auto add_cut = [&](double u) {
        if (u > 0 && u < 1) cuts.push_back(u);
    };
    bool any = false;
    for (size_t i = 0; i < enabled_.size(); ++i) {
        ranges[i] = item_interval(*enabled_[i], f, b);
        if (ranges[i].empty()) continue;
        any = true;
        add_cut(ranges[i].lo);
        add_cut(ranges[i].hi);
        if (const auto* c = std::get_if<CurveItem>(&enabled_[i]->shape)) {
            const double dd = double(b.density) - f.density;
            // The curve's points between the two densities (the others cut outside [0, 1]).
            if (dd != 0) {
                const double lo = std::min(double(f.density), double(b.density)),
                             hi = std::max(double(f.density), double(b.density));
                for (size_t k = c->first_at_or_above(lo);
                     k < c->points.size() && c->points[k].density <= hi; ++k)
                    add_cut((c->points[k].density - f.density) / dd);
            }
        }
    }
    RgbaD out;
    if (!any || length <= 0) return out;
    // Where n.l or n.h changes sign the absolute value has a kink: cut there too.
    for (const Vec3f* dir : {&L.light, &L.half}) {
        const double a = dot(f.normal, *dir), z = dot(b.normal, *dir);
        if ((a < 0) != (z < 0) && a != z) add_cut(a / (a - z));
    }
    cuts.push_back(0);
    cuts.push_back(1);
    std::sort(cuts.begin(), cuts.end());
    const int ncuts = int(cuts.size());

    double transmittance = 1;
    double color[3] = {0, 0, 0};
    for (int c = 0; c + 1 < ncuts; ++c) {
        const double u0 = cuts[c], u1 = cuts[c + 1];
        if (u1 - u0 <= 0) continue;
        const double um = 0.5 * (u0 + u1);
        const TfItem* item = nullptr;
        for (size_t i = 0; i < enabled_.size(); ++i) {
            const Interval& r = ranges[i];
            if (!r.empty() && um >= r.lo && um <= r.hi) {
                item = enabled_[i];
                break;
            }
        }
        if (!item) continue;
        const double piece = (u1 - u0) * length;
        const auto density_at = [&](double u) {
            return f.density + u * (double(b.density) - f.density);
        };
        const auto gradient_at = [&](double u) {
            return f.gradient + u * (double(b.gradient) - f.gradient);
        };
        double local[3] = {0, 0, 0};
        double depth = 0;
        if (std::holds_alternative<BoxItem>(item->shape)) {
            const Material m = item_material(*item, density_at(um), gradient_at(um), sx_);
            const double tau = m.tau;
            depth = tau * piece;
            if (!m.needs_lighting()) {
                add_source(m, Lit{}, segment_emission_weight(tau, piece), local);
            } else {
                const int panels = std::max(2, int(std::ceil(depth)));
                for (int p = 0; p < panels; ++p) {
                    const double pa = u0 + (u1 - u0) * p / panels;
                    const double len = piece / panels;
                    const double before = tau * len * p;
                    for (int g = 0; g < 8; ++g) {
                        const GaussNode gn = gauss8(g);
                        const double w = gn.w * len;
                        const double s = gn.s;
                        const double u = pa + s * (u1 - u0) / panels;
                        add_source(m, lighting_at(f, b, u, L),
                                   w * std::exp(-(before + tau * len * s)), local);
                    }
                }
            }
        } else {
            // Extinction varies: midpoint rule on panels, as many as the variation of the
            // optical depth over the piece asks for (a piece of constant extinction is
            // exact with any count; a steep ramp gets up to 512).
            const double tau0 = item_material(*item, density_at(u0), gradient_at(u0), sx_).tau;
            const double tau1 = item_material(*item, density_at(u1), gradient_at(u1), sx_).tau;
            const double taum = item_material(*item, density_at(um), gradient_at(um), sx_).tau;
            const double variation =
                (std::fabs(tau1 - tau0) + std::fabs(tau0 + tau1 - 2 * taum)) * piece;
            const int panels = std::clamp(int(std::ceil(16.0 * variation)) + 4, 4, 512);
            const double len = piece / panels;
            for (int p = 0; p < panels; ++p) {
                const double u = u0 + (u1 - u0) * (p + 0.5) / panels;
                const Material m = item_material(*item, density_at(u), gradient_at(u), sx_);
                const double att = std::exp(-depth);
                add_source(m, lighting_at(f, b, u, L), att * segment_emission_weight(m.tau, len),
                           local);
                depth += double(m.tau) * len;
                if (depth > 30) break;  // transmittance below 1e-13: the rest cannot show
            }
        }
        for (int k = 0; k < 3; ++k) color[k] += transmittance * local[k];
        transmittance *= std::exp(-depth);
        if (transmittance < 1e-12) {
            transmittance = 0;
            break;
        }
    }
    out.r = color[0];
    out.g = color[1];
    out.b = color[2];
    out.a = 1 - transmittance;
    return out;
}

}  // namespace vvis
