// Helpers for the renderer tests: transfer-function items built in one line, a lit ramp TF
// and square views.
#pragma once

#include "classify/transfer_function.h"
#include "cpu/renderer.h"

namespace vvis::test {

// A box over the density range [d0, d1] and every gradient length.
inline TfItem box_item(double d0, double d1, Rgb emissive, double absorptivity, Rgb diffuse = {}) {
    TfItem it;
    BoxItem b;
    b.density = {d0, d1};
    b.gradient = {0, 1};
    b.emissive = emissive;
    b.diffuse = diffuse;
    b.absorptivity = absorptivity;
    it.shape = b;
    return it;
}

// A lit 1D ramp: transparent below density 0.44, rising to `opacity` per step at 0.56 and
// constant above, white to warm, headlight shading (ambient 0.2, diffuse 0.7, specular 0.3,
// exponent 20).
inline TransferFunction ramp_tf(double opacity) {
    TfItem it;
    CurveItem c;
    c.points = {
        {0.44, {1, 1, 1}, 0.0}, {0.56, {1, 0.8f, 0.6f}, opacity}, {1.0, {1, 0.8f, 0.6f}, opacity}};
    c.shading = {0.2, 0.7, 0.3, 20};
    it.shape = c;
    TransferFunction tf;
    tf.items = {it};
    return tf;
}

// A size x size view at the given azimuth and elevation (degrees), the rest as View's defaults.
inline View view_at(double azimuth, double elevation, int size = 96) {
    View v;
    v.width = v.height = size;
    v.azimuth = azimuth;
    v.elevation = elevation;
    return v;
}

}  // namespace vvis::test
