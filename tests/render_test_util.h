// Helpers for the renderer tests: transfer-function items built in one line.
#pragma once

#include "classify/transfer_function.h"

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

}  // namespace vvis::test
