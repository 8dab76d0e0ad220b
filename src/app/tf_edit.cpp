#include "app/tf_edit.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>

namespace vvis::app {

int pick_curve_point(const CurveItem& c, double d, double a, double rd, double ra) {
    int best = -1;
    double best_r2 = 1;  // inside the ellipse: (dd/rd)^2 + (da/ra)^2 <= 1
    for (size_t k = 0; k < c.points.size(); ++k) {
        const double x = (c.points[k].density - d) / rd, y = (c.points[k].opacity - a) / ra;
        const double r2 = x * x + y * y;
        if (r2 <= best_r2) best = int(k), best_r2 = r2;
    }
    return best;
}

size_t add_curve_point(CurveItem& c, double d, double a) {
    CurvePoint p;
    p.density = std::clamp(d, 0.0, 1.0);
    p.opacity = std::clamp(a, 0.0, 1.0);
    const size_t k = c.first_at_or_above(p.density);
    if (c.points.empty()) {
        p.color = {1, 1, 1};
    } else if (k == 0) {
        p.color = c.points.front().color;
    } else if (k == c.points.size()) {
        p.color = c.points.back().color;
    } else {
        const CurvePoint &lo = c.points[k - 1], &hi = c.points[k];
        const double w =
            hi.density > lo.density ? (p.density - lo.density) / (hi.density - lo.density) : 0;
        const auto mix = [&](float x, float y) { return float(x + w * (y - x)); };
        p.color = {mix(lo.color.r, hi.color.r), mix(lo.color.g, hi.color.g),
                   mix(lo.color.b, hi.color.b)};
    }
    c.points.insert(c.points.begin() + long(k), p);
    return k;
}

void move_curve_point(CurveItem& c, size_t k, double d, double a) {
    if (k >= c.points.size()) return;
    const double lo = k > 0 ? c.points[k - 1].density : 0.0;
    const double hi = k + 1 < c.points.size() ? c.points[k + 1].density : 1.0;
    c.points[k].density = std::clamp(d, lo, std::max(lo, hi));
    c.points[k].opacity = std::clamp(a, 0.0, 1.0);
}

double decimal_of(float f) {
    if (!std::isfinite(f)) return double(f);
    char buf[32];
    const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf - 1, f);
    *r.ptr = 0;
    return std::strtod(buf, nullptr);
}

}  // namespace vvis::app
