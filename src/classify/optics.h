// The optical model's per-segment formulas (DESIGN.md section 3, Max 1995), one definition
// used by every renderer.
#pragma once

#include <cmath>

namespace vvis {

// Opacity of a segment of length delta with constant extinction tau: 1 - exp(-tau*delta),
// never the first-order tau*delta.
inline double segment_alpha(double tau, double delta) {
    return -std::expm1(-tau * delta);
}

// Weight w such that a segment with constant tau and source q contributes colour q*w:
// w = (1 - exp(-tau*delta)) / tau, evaluated stably (w -> delta as tau*delta -> 0).
inline double segment_emission_weight(double tau, double delta) {
    const double x = tau * delta;
    if (x == 0) return delta;
    return -std::expm1(-x) / tau;  // expm1 keeps full precision for small x
}

// Opacity correction for an opacity alpha tabulated at base length base_delta used over
// length delta: alpha' = 1 - (1 - alpha)^(delta/base_delta). Exact for constant extinction,
// so two corrected half steps compose to one full step.
inline double correct_opacity(double alpha, double base_delta, double delta) {
    if (alpha >= 1.0) return 1.0;
    if (alpha <= 0.0) return 0.0;
    return -std::expm1(std::log1p(-alpha) * (delta / base_delta));
}

// Extinction (per unit length) of an opacity given per base length: -ln(1 - alpha)/base.
inline double extinction_from_opacity(double alpha, double base_delta) {
    return -std::log1p(-alpha) / base_delta;
}

}  // namespace vvis
