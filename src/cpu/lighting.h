// Per-sample lighting terms from an interpolated gradient (DESIGN section 3): the normal is
// -grad/|grad|, two-sided; where the gradient vanishes the lighting terms are 0.
#pragma once

#include <algorithm>
#include <cmath>

#include "classify/segment.h"
#include "cpu/raycast.h"

namespace vvis {

struct LightTerms {
    float n_dot_l = 0, n_dot_h = 0;  // absolute values
};

inline __attribute__((always_inline)) LightTerms light_terms(const float3& gradient, float length,
                                                             const Vec3f& light,
                                                             const Vec3f& half) {
    if (!(length > 1e-12f)) return {};
    const float inv = 1.0f / length;
    const float nx = -gradient.x * inv, ny = -gradient.y * inv, nz = -gradient.z * inv;
    return {std::fabs(nx * light.x + ny * light.y + nz * light.z),
            std::fabs(nx * half.x + ny * half.y + nz * half.z)};
}

inline Vec3f to_vec3f(const Vec3& v) {
    return {float(v.x), float(v.y), float(v.z)};
}

// The TF's gradient coordinate is at most 1: an interpolated length can exceed the field's
// max_length by a rounding, and items test their gradient ranges exactly (a box up to 1
// dropped those samples: raycast-2 on a 2^3 ramp lost 15 % of its alpha).
inline SegmentSample segment_sample(const GridSample& s, double inv_gradient_max) {
    return {s.density,
            std::min(1.0f, float(s.gradient_length * inv_gradient_max)),
            {-s.gradient.x, -s.gradient.y, -s.gradient.z}};
}

}  // namespace vvis
