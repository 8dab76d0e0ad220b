#include "classify/visibility.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace vvis {

namespace {
bool nonzero(const Rgb& c) {
    return c.r > 0 || c.g > 0 || c.b > 0;
}

// Does the item's region meet the cell [d0,d1] x [g0,g1] where it is visible?
bool item_meets_cell(const TfItem& item, double d0, double d1, double g0, double g1) {
    if (const auto* b = std::get_if<BoxItem>(&item.shape))
        return b->density.min <= d1 && b->density.max >= d0 && b->gradient.min <= g1 &&
               b->gradient.max >= g0;
    if (const auto* c = std::get_if<CurveItem>(&item.shape)) {
        // Visible where the piecewise-linear opacity is positive (or colour with ambient).
        const auto& p = c->points;
        if (p.size() == 1) return p[0].opacity > 0 && p[0].density >= d0 && p[0].density <= d1;
        // Segments [k - 1, k] meeting [d0, d1]: from the first with p[k] >= d0 while
        // p[k - 1] <= d1 (a binary search, then only the segments inside the cell).
        for (size_t k = std::max<size_t>(1, c->first_at_or_above(d0));
             k < p.size() && p[k - 1].density <= d1; ++k)
            if (p[k - 1].opacity > 0 || p[k].opacity > 0) return true;
        return false;
    }
    const auto& t = std::get<TriangleItem>(item.shape);
    const double glo = std::max(g0, t.gradient_min), ghi = std::min(g1, t.gradient_max);
    if (glo > ghi) return false;
    const double reach = t.half_width * ghi / t.gradient_max;  // widest inside the cell
    const double dist = t.density < d0 ? d0 - t.density : (t.density > d1 ? t.density - d1 : 0);
    return dist <= reach;
}
}  // namespace

bool item_can_be_visible(const TfItem& item) {
    if (!item.enabled) return false;
    if (const auto* b = std::get_if<BoxItem>(&item.shape))
        return b->absorptivity > 0 || nonzero(b->emissive) || nonzero(b->diffuse) ||
               nonzero(b->specular);
    if (const auto* c = std::get_if<CurveItem>(&item.shape)) {
        for (const CurvePoint& p : c->points)
            if (p.opacity > 0) return true;
        return false;
    }
    return std::get<TriangleItem>(item.shape).opacity > 0;
}

Visibility::Visibility(const TransferFunction& tf, int density_bins, int gradient_bins)
    : tf_(&tf), nd_(density_bins), ng_(gradient_bins) {
    VVIS_CHECK(density_bins >= 1 && gradient_bins >= 1);
    needs_gradients_ = tf.needs_gradient_length() || tf.needs_normals();
    std::vector<const TfItem*> items;
    for (const TfItem& item : tf.items)
        if (item_can_be_visible(item)) items.push_back(&item);
    sat_.assign(size_t(nd_ + 1) * size_t(ng_ + 1), 0);
    const double hd = 1.0 / nd_, hg = 1.0 / ng_;
    for (int j = 0; j < ng_; ++j) {
        for (int i = 0; i < nd_; ++i) {
            bool vis = false;
            for (const TfItem* item : items) {
                if (item_meets_cell(*item, i * hd, (i + 1) * hd, j * hg, (j + 1) * hg)) {
                    vis = true;
                    break;
                }
            }
            visible_cells_ += vis;
            sat_[size_t(j + 1) * size_t(nd_ + 1) + size_t(i + 1)] =
                int32_t(vis) + sat_[size_t(j) * size_t(nd_ + 1) + size_t(i + 1)] +
                sat_[size_t(j + 1) * size_t(nd_ + 1) + size_t(i)] -
                sat_[size_t(j) * size_t(nd_ + 1) + size_t(i)];
        }
    }
}

int Visibility::cell(float v, int n, bool upper) const {
    // Cells are [k/n, (k+1)/n]; a value on a boundary belongs to both neighbours.
    const double x = double(v) * n;
    int k = upper ? int(std::floor(x)) : int(std::ceil(x)) - 1;
    if (!upper && x == std::floor(x)) k = int(x) - 1;
    return std::clamp(k, 0, n - 1);
}

bool Visibility::any_visible(float dmin, float dmax, float gmin, float gmax) const {
    if (visible_cells_ == 0) return false;
    if (!(dmin <= dmax) || !(gmin <= gmax)) return true;  // NaN: be safe
    const int i0 = cell(dmin, nd_, false), i1 = cell(dmax, nd_, true);
    const int j0 = cell(gmin, ng_, false), j1 = cell(gmax, ng_, true);
    const auto at = [&](int i, int j) { return sat_[size_t(j) * size_t(nd_ + 1) + size_t(i)]; };
    const int32_t count = at(i1 + 1, j1 + 1) - at(i0, j1 + 1) - at(i1 + 1, j0) + at(i0, j0);
    return count > 0;
}

bool Visibility::visible(float density, float gradient) const {
    return !tf_->evaluate(density, gradient, 1.0).transparent();
}

}  // namespace vvis
