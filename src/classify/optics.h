// The optical model's per-segment formulas (DESIGN.md section 3, Max 1995), one definition
// used by every renderer.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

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

// segment_alpha in float for hot loops (shear-warp's partial slabs): 1 - exp(-x) for x >= 0
// only (negative x is outside its contract), 1 for x = inf, NaN for NaN; within float rounding
// of -expm1(-x) (6.0e-8 relative at worst; tests/test_classify_model),
// inline and without a library call (libm's expm1f was 6 % of a Marschner-Lobb frame).
// Below 1/2 the series x (1 - x/2 (1 - x/3 (...))) to x^10; above, exp(-x) = 2^-k exp(-r)
// with r = x - k ln 2 in [-ln 2 / 2, ln 2 / 2] and exp's series to r^9 (error < 1e-10).
inline float fast_segment_alpha(float xf) {
    // 1 / i (multiplications: a division by a constant stays a division in IEEE code).
    constexpr double kInv[11] = {0,       1,       1.0 / 2, 1.0 / 3, 1.0 / 4, 1.0 / 5,
                                 1.0 / 6, 1.0 / 7, 1.0 / 8, 1.0 / 9, 1.0 / 10};
    const double x = xf;
    if (x < 0.5) {
        double t = 1;
        for (int i = 10; i >= 2; --i) t = 1 - x * kInv[i] * t;
        return float(x * t);
    }
    if (!(x < 700)) return x == x ? 1.0f : xf;  // exp(-x) is 0 in float long before
    constexpr double kInvLn2 = 1.4426950408889634, kLn2 = 0.6931471805599453;
    const int k = int(x * kInvLn2 + 0.5);
    const double r = x - k * kLn2;
    double e = 1;
    for (int i = 9; i >= 1; --i) e = 1 - r * kInv[i] * e;  // exp(-r)
    // 2^-k as a double's bits (k <= 1010 here, so 1023 - k stays a normal exponent).
    const uint64_t bits = uint64_t(1023 - k) << 52;
    double scale;
    std::memcpy(&scale, &bits, sizeof scale);
    return float(1 - e * scale);
}

// Extinction (per unit length) of an opacity given per base length: -ln(1 - alpha)/base.
inline double extinction_from_opacity(double alpha, double base_delta) {
    return -std::log1p(-alpha) / base_delta;
}

}  // namespace vvis
