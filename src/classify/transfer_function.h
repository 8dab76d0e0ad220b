// The transfer-function model (DESIGN.md section 4): an ordered list of items; for a sample
// (density, gradient length) the first enabled item that contains it gives the material;
// none -> fully transparent. Three kinds of item: box (vvis element), curve (1D colour and
// opacity over density) and triangle (Levoy/Kniss 2D widget).
//
// Units: density and gradient length are normalised to [0, 1] (DESIGN section 3: gradient
// length divided by the volume's maximum). Absorptivity and curve/triangle opacity are per
// unit of the X voxel spacing sx (the length of step 1); compile() turns them into
// per-world-unit extinction and source terms.
#pragma once

#include <string>
#include <variant>
#include <vector>

namespace vvis {

struct Rgb {
    float r = 0, g = 0, b = 0;
    bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
};

struct ValueRange {
    double min = 0, max = 1;
    bool contains(double v) const { return v >= min && v <= max; }
    bool operator==(const ValueRange& o) const { return min == o.min && max == o.max; }
};

// vvis element: a box in the (density, gradient length) plane with a vvis material.
struct BoxItem {
    ValueRange density, gradient;
    Rgb emissive, diffuse, specular;
    double glossiness = 20;
    double absorptivity = 0;  // extinction per step-1 length
    bool operator==(const BoxItem& o) const;
};

// Phong coefficients of curve and triangle items (TU/e assignment defaults).
struct Shading {
    double ambient = 0.1, diffuse = 0.7, specular = 0.2, exponent = 100;
    bool operator==(const Shading& o) const;
};

struct CurvePoint {
    double density = 0;
    Rgb color;
    double opacity = 0;  // per step-1 length, in [0, 1]
    bool operator==(const CurvePoint& o) const;
};

// 1D piecewise-linear colour and opacity over density; contains the densities between its
// first and last point (any gradient length).
struct CurveItem {
    std::vector<CurvePoint> points;  // sorted by density, at least one
    Shading shading;
    bool operator==(const CurveItem& o) const;
    // The first point whose density is >= d (points.size() when none): a binary search, so
    // a curve of 10^6 points costs a classification of a few ms, not minutes.
    size_t first_at_or_above(double d) const;
};

// Kniss-style triangle: apex at `density` on the gradient axis (gradient 0), half-width
// `half_width` reached at gradient_max; contains (d, g) when gradient_min <= g <=
// gradient_max and |d - density| <= half_width * g / gradient_max. With ramp, the opacity
// falls linearly from `opacity` on the vertical line through the apex to 0 at the slanted
// borders.
struct TriangleItem {
    double density = 0.5, half_width = 0.05;
    double gradient_min = 0, gradient_max = 1;
    bool ramp = false;
    Rgb color{1, 1, 1};
    double opacity = 1;
    Shading shading;
    bool operator==(const TriangleItem& o) const;
};

struct TfItem {
    std::string description;
    bool enabled = true;
    std::variant<BoxItem, CurveItem, TriangleItem> shape;
    bool operator==(const TfItem& o) const;
};

// A compiled material in world units. For a unit normal n, light direction l and half
// vector h, the source density is
//   q = emission + diffuse * |n.l| + specular * |n.h|^glossiness      (RGB per world unit)
// and the extinction is tau (1 / world unit). Box items map directly (divided by sx);
// curve and triangle items are opacity weighted: tau = -ln(1 - a)/sx and
// emission = tau*ka*C, diffuse = tau*kd*C, specular = tau*ks (white).
struct Material {
    float tau = 0;
    Rgb emission, diffuse, specular;
    float glossiness = 1;
    // Produces neither opacity nor emission under any lighting.
    bool transparent() const {
        return tau <= 0 && emission == Rgb{} && diffuse == Rgb{} && specular == Rgb{};
    }
    bool needs_lighting() const { return !(diffuse == Rgb{}) || !(specular == Rgb{}); }
};

// Curve/triangle opacity is clamped to at most this, so tau stays finite.
constexpr double kMaxItemOpacity = 1.0 - 1e-6;

class TransferFunction {
  public:
    std::vector<TfItem> items;

    // The first enabled item containing (density, gradient), or nullptr.
    const TfItem* first_match(double density, double gradient) const;

    // The material at (density, gradient) for a volume whose X spacing is sx.
    Material evaluate(double density, double gradient, double sx) const;

    // Does any enabled item depend on the gradient length, or shade? If not, the
    // renderers need no gradients at all.
    bool needs_gradient_length() const;
    bool needs_normals() const;

    // Throws InputError(file, item description) when an item is inconsistent (min > max,
    // negative absorptivity, opacity outside [0,1], NaN, unsorted curve points...).
    void validate(const std::string& file) const;

    bool operator==(const TransferFunction& o) const { return items == o.items; }
};

// The material of one item at (density, gradient); the item must contain the point.
Material item_material(const TfItem& item, double density, double gradient, double sx);
bool item_contains(const TfItem& item, double density, double gradient);

// The source density q for a material lit by a white light of unit intensity:
// q = emission + diffuse*|n.l| + specular*|n.h|^glossiness (two-sided).
Rgb shade(const Material& m, float n_dot_l, float n_dot_h);
// x^exponent for x in [0, 1]; integer exponents by repeated squaring.
float specular_power(float x, float exponent);

// The colour a material shows as an opaque surface lit by the headlight (first-hit): its
// source per unit extinction q/tau (for curve and triangle items exactly their shaded
// colour C*(ka + kd|n.l|) + ks|n.h|^n), or q*sx for a material that does not absorb;
// a transparent material shows grey, 0.1 + 0.9|n.l|. Clamped to [0, 1].
Rgb surface_color(const Material& m, float n_dot_l, float n_dot_h, double sx);

}  // namespace vvis
