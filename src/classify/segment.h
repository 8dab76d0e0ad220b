// Exact segment integration for ray casting 2 (DESIGN.md section 4).
//
// Between two samples the density, the gradient length and the normal are interpolated
// linearly. Every item's containment region is convex in (density, gradient), so along the
// segment each item covers one interval of the segment parameter u in [0, 1]. The segment
// is cut at all interval ends (and where n.l or n.h change sign, or where a curve passes a
// control point); on each piece the first enabled item containing its midpoint gives the
// material (first fit), and the pieces are composited front to back with their colour
// attenuated inside the piece:
//  - box items have constant extinction, so the opacity of a piece is exactly
//    1 - exp(-tau L); their source term varies only through the interpolated normal and is
//    integrated with 8-point Gauss-Legendre quadrature (closed form when unlit);
//  - curve and triangle items vary in extinction too; their pieces are sub-stepped
//    (midpoint rule on panels of optical depth <= 1/16, second order).
#pragma once

#include <vector>

#include "classify/transfer_function.h"

namespace vvis {

struct Vec3f {
    float x = 0, y = 0, z = 0;
};

// Unit light direction and unit half vector for one white directional light.
struct LightDirections {
    Vec3f light{0, 0, 1};
    Vec3f half{0, 0, 1};
};

struct SegmentSample {
    float density = 0;
    float gradient = 0;  // normalised gradient length
    Vec3f normal;        // any length; zero where the gradient vanishes (no lighting)
};

// Premultiplied colour and opacity, in double so that long rays composite without drift.
struct RgbaD {
    double r = 0, g = 0, b = 0, a = 0;
};

class SegmentIntegrator {
  public:
    SegmentIntegrator(const TransferFunction& tf, double sx);
    // The contribution of the segment front -> back of the given world length.
    RgbaD integrate(const SegmentSample& front, const SegmentSample& back, double length,
                    const LightDirections& lights) const;

  private:
    const TransferFunction& tf_;
    double sx_;
    std::vector<const TfItem*> enabled_;
};

}  // namespace vvis
