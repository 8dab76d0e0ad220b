// The TF editor's curve-point editing, apart from the GUI so that it can be tested: a
// click on a point grabs it, a click elsewhere adds one there (and grabs it), a drag moves
// the grabbed point, a right click removes the point under the mouse. Positions are
// (density, opacity); the pick radii are what a few screen pixels are in those units.
#pragma once

#include <cstddef>

#include "classify/transfer_function.h"

namespace vvis::app {

// The point nearest (d, a) within the ellipse of radii (rd, ra), or -1.
int pick_curve_point(const CurveItem& c, double d, double a, double rd, double ra);
// Inserts a point at (d, a) in density order, its colour interpolated between its
// neighbours' (white for the first point); returns its index.
size_t add_curve_point(CurveItem& c, double d, double a);
// Moves point k to (d, a): opacity clamped to [0, 1], density to [0, 1] and between its
// neighbours' densities, so that points never pass each other and k stays the same point.
void move_curve_point(CurveItem& c, size_t k, double d, double a);

// The double whose shortest decimal is float f's (the editor's widgets edit floats; the TF
// holds doubles): 0.3f gives 0.3, so a saved TF says 0.3, not 0.30000001192092896.
double decimal_of(float f);

}  // namespace vvis::app
