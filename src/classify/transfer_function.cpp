#include "classify/transfer_function.h"

#include <algorithm>
#include <cmath>

#include "classify/optics.h"
#include "core/error.h"

namespace vvis {

bool BoxItem::operator==(const BoxItem& o) const {
    return density == o.density && gradient == o.gradient && emissive == o.emissive &&
           diffuse == o.diffuse && specular == o.specular && glossiness == o.glossiness &&
           absorptivity == o.absorptivity;
}
bool Shading::operator==(const Shading& o) const {
    return ambient == o.ambient && diffuse == o.diffuse && specular == o.specular &&
           exponent == o.exponent;
}
bool CurvePoint::operator==(const CurvePoint& o) const {
    return density == o.density && color == o.color && opacity == o.opacity;
}
bool CurveItem::operator==(const CurveItem& o) const {
    return points == o.points && shading == o.shading;
}
bool TriangleItem::operator==(const TriangleItem& o) const {
    return density == o.density && half_width == o.half_width && gradient_min == o.gradient_min &&
           gradient_max == o.gradient_max && ramp == o.ramp && color == o.color &&
           opacity == o.opacity && shading == o.shading;
}
bool TfItem::operator==(const TfItem& o) const {
    return description == o.description && enabled == o.enabled && shape == o.shape;
}

bool item_contains(const TfItem& item, double density, double gradient) {
    if (const auto* box = std::get_if<BoxItem>(&item.shape))
        return box->density.contains(density) && box->gradient.contains(gradient);
    if (const auto* curve = std::get_if<CurveItem>(&item.shape))
        return !curve->points.empty() && density >= curve->points.front().density &&
               density <= curve->points.back().density;
    const auto& tri = std::get<TriangleItem>(item.shape);
    if (gradient < tri.gradient_min || gradient > tri.gradient_max) return false;
    return std::fabs(density - tri.density) <= tri.half_width * gradient / tri.gradient_max;
}

static Rgb scaled(const Rgb& c, double s) {
    return {float(c.r * s), float(c.g * s), float(c.b * s)};
}

// Opacity-weighted Phong material of curve and triangle items (DESIGN section 3).
static Material weighted_material(double opacity, const Rgb& color, const Shading& sh, double sx) {
    Material m;
    const double a = std::clamp(opacity, 0.0, kMaxItemOpacity);
    const double tau = extinction_from_opacity(a, sx);
    m.tau = float(tau);
    m.emission = scaled(color, tau * sh.ambient);
    m.diffuse = scaled(color, tau * sh.diffuse);
    m.specular = scaled(Rgb{1, 1, 1}, tau * sh.specular);
    m.glossiness = float(sh.exponent);
    return m;
}

size_t CurveItem::first_at_or_above(double d) const {
    return size_t(std::lower_bound(points.begin(), points.end(), d,
                                   [](const CurvePoint& p, double x) { return p.density < x; }) -
                  points.begin());
}

static void curve_at(const CurveItem& c, double density, Rgb* color, double* opacity) {
    const auto& p = c.points;
    if (density <= p.front().density) {
        *color = p.front().color;
        *opacity = p.front().opacity;
        return;
    }
    // The segment [i - 1, i] with p[i - 1] < density <= p[i] (i >= 1 here).
    for (size_t i = c.first_at_or_above(density); i < p.size(); ++i) {
        if (density <= p[i].density) {
            const double span = p[i].density - p[i - 1].density;
            const double t = span > 0 ? (density - p[i - 1].density) / span : 1.0;
            const auto lerp = [t](double a, double b) { return a + t * (b - a); };
            *color = {float(lerp(p[i - 1].color.r, p[i].color.r)),
                      float(lerp(p[i - 1].color.g, p[i].color.g)),
                      float(lerp(p[i - 1].color.b, p[i].color.b))};
            *opacity = lerp(p[i - 1].opacity, p[i].opacity);
            return;
        }
    }
    *color = p.back().color;
    *opacity = p.back().opacity;
}

Material item_material(const TfItem& item, double density, double gradient, double sx) {
    if (const auto* box = std::get_if<BoxItem>(&item.shape)) {
        Material m;
        m.tau = float(box->absorptivity / sx);
        m.emission = scaled(box->emissive, 1.0 / sx);
        m.diffuse = scaled(box->diffuse, 1.0 / sx);
        m.specular = scaled(box->specular, 1.0 / sx);
        m.glossiness = float(box->glossiness);
        return m;
    }
    if (const auto* curve = std::get_if<CurveItem>(&item.shape)) {
        Rgb color;
        double opacity;
        curve_at(*curve, density, &color, &opacity);
        return weighted_material(opacity, color, curve->shading, sx);
    }
    const auto& tri = std::get<TriangleItem>(item.shape);
    double opacity = tri.opacity;
    if (tri.ramp) {
        const double width = tri.half_width * gradient / tri.gradient_max;
        opacity = width > 0 ? tri.opacity * (1.0 - std::fabs(density - tri.density) / width)
                            : tri.opacity;
        opacity = std::max(0.0, opacity);
    }
    return weighted_material(opacity, tri.color, tri.shading, sx);
}

const TfItem* TransferFunction::first_match(double density, double gradient) const {
    for (const TfItem& item : items)
        if (item.enabled && item_contains(item, density, gradient)) return &item;
    return nullptr;
}

Material TransferFunction::evaluate(double density, double gradient, double sx) const {
    const TfItem* item = first_match(density, gradient);
    return item ? item_material(*item, density, gradient, sx) : Material{};
}

bool TransferFunction::needs_gradient_length() const {
    for (const TfItem& item : items) {
        if (!item.enabled) continue;
        if (const auto* box = std::get_if<BoxItem>(&item.shape)) {
            if (box->gradient.min > 0 || box->gradient.max < 1) return true;
        } else if (std::holds_alternative<TriangleItem>(item.shape)) {
            return true;
        }
    }
    return false;
}

bool TransferFunction::needs_normals() const {
    for (const TfItem& item : items) {
        if (!item.enabled) continue;
        if (const auto* box = std::get_if<BoxItem>(&item.shape)) {
            if (!(box->diffuse == Rgb{}) || !(box->specular == Rgb{})) return true;
        } else {
            const Shading& sh = std::holds_alternative<CurveItem>(item.shape)
                                    ? std::get<CurveItem>(item.shape).shading
                                    : std::get<TriangleItem>(item.shape).shading;
            if (sh.diffuse != 0 || sh.specular != 0) return true;
        }
    }
    return false;
}

namespace {
void require(bool ok, const std::string& file, const TfItem& item, size_t index,
             const std::string& what) {
    if (!ok) {
        const std::string name = "item " + std::to_string(index + 1) +
                                 (item.description.empty() ? "" : " '" + item.description + "'");
        throw InputError(file, name, what);
    }
}
bool finite_color(const Rgb& c) {
    return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b) && c.r >= 0 && c.g >= 0 &&
           c.b >= 0;
}
bool good_shading(const Shading& s) {
    return std::isfinite(s.ambient) && std::isfinite(s.diffuse) && std::isfinite(s.specular) &&
           std::isfinite(s.exponent) && s.ambient >= 0 && s.diffuse >= 0 && s.specular >= 0 &&
           s.exponent >= 0;
}
bool good_range(const ValueRange& r) {
    return std::isfinite(r.min) && std::isfinite(r.max) && r.min <= r.max;
}
}  // namespace

void TransferFunction::validate(const std::string& file) const {
    for (size_t i = 0; i < items.size(); ++i) {
        const TfItem& it = items[i];
        if (const auto* b = std::get_if<BoxItem>(&it.shape)) {
            require(good_range(b->density), file, it, i, "density needs finite min <= max");
            require(good_range(b->gradient), file, it, i, "gradient needs finite min <= max");
            require(
                finite_color(b->emissive) && finite_color(b->diffuse) && finite_color(b->specular),
                file, it, i, "colours must be finite and non-negative");
            require(std::isfinite(b->glossiness) && b->glossiness >= 0, file, it, i,
                    "glossiness must be finite and non-negative");
            require(std::isfinite(b->absorptivity) && b->absorptivity >= 0, file, it, i,
                    "absorptivity must be finite and non-negative");
        } else if (const auto* c = std::get_if<CurveItem>(&it.shape)) {
            require(!c->points.empty(), file, it, i, "a curve needs at least one point");
            for (size_t k = 0; k < c->points.size(); ++k) {
                const CurvePoint& p = c->points[k];
                require(std::isfinite(p.density), file, it, i, "point density must be finite");
                require(k == 0 || p.density >= c->points[k - 1].density, file, it, i,
                        "points must be sorted by density");
                require(finite_color(p.color), file, it, i,
                        "colours must be finite and non-negative");
                require(std::isfinite(p.opacity) && p.opacity >= 0 && p.opacity <= 1, file, it, i,
                        "opacity must lie in [0, 1]");
            }
            require(good_shading(c->shading), file, it, i,
                    "shading coefficients must be finite and non-negative");
        } else {
            const auto& t = std::get<TriangleItem>(it.shape);
            require(std::isfinite(t.density), file, it, i, "density must be finite");
            require(std::isfinite(t.half_width) && t.half_width >= 0, file, it, i,
                    "half-width must be finite and non-negative");
            require(std::isfinite(t.gradient_min) && std::isfinite(t.gradient_max) &&
                        t.gradient_min <= t.gradient_max && t.gradient_max > 0,
                    file, it, i, "needs finite 0 < gradient-max and gradient-min <= gradient-max");
            require(finite_color(t.color), file, it, i, "colour must be finite and non-negative");
            require(std::isfinite(t.opacity) && t.opacity >= 0 && t.opacity <= 1, file, it, i,
                    "opacity must lie in [0, 1]");
            require(good_shading(t.shading), file, it, i,
                    "shading coefficients must be finite and non-negative");
        }
    }
}

float specular_power(float x, float exponent) {
    // Integer exponents (the common case: 20, 100) by repeated squaring, exact to float
    // rounding and several times faster than pow.
    const int e = int(exponent);
    if (float(e) == exponent && e >= 0 && e <= 1024) {
        float result = 1, base = x;
        for (int k = e; k > 0; k >>= 1) {
            if (k & 1) result *= base;
            base *= base;
        }
        return result;
    }
    return std::pow(x, exponent);
}

Rgb shade(const Material& m, float n_dot_l, float n_dot_h) {
    const float d = std::fabs(n_dot_l);
    const float s = m.specular == Rgb{} ? 0.0f : specular_power(std::fabs(n_dot_h), m.glossiness);
    return {m.emission.r + m.diffuse.r * d + m.specular.r * s,
            m.emission.g + m.diffuse.g * d + m.specular.g * s,
            m.emission.b + m.diffuse.b * d + m.specular.b * s};
}

Rgb surface_color(const Material& m, float n_dot_l, float n_dot_h, double sx) {
    if (m.transparent()) {
        const float g = 0.1f + 0.9f * std::fabs(n_dot_l);
        return {g, g, g};
    }
    const Rgb q = shade(m, n_dot_l, n_dot_h);
    const double scale = m.tau > 0 ? 1.0 / m.tau : sx;
    const auto c = [scale](float v) { return float(std::clamp(v * scale, 0.0, 1.0)); };
    return {c(q.r), c(q.g), c(q.b)};
}

}  // namespace vvis
